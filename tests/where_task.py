"""Tasks that say where they ran, for the tests of the executors (issue 15): in which process,
and with which threads."""
from __future__ import annotations

import os
import threading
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


def native_threads(chunk):
    """For each value: how many threads this process runs, and how many of them Python
    did not start (a BLAS library's own, say), from /proc/self/task."""
    ours = {t.native_id for t in threading.enumerate()}
    tasks = {int(t) for t in os.listdir("/proc/self/task")}
    return [(len(tasks), len(tasks - ours)) for _ in chunk]
