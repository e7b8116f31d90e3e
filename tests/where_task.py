"""A task that says where it ran, for the tests of the adaptive executor (issue 15)."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Where:
    """Takes ``seconds`` per value and gives (process id, value) for each; raises on ``bad``."""

    seconds: float = 0.0
    bad: float | None = None

    def __call__(self, chunk):
        time.sleep(self.seconds * len(chunk))
        if self.bad is not None and self.bad in chunk:
            raise ArithmeticError(f"cannot do {self.bad}")
        return [(os.getpid(), v) for v in chunk]
