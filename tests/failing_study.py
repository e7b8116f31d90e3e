"""A study whose task fails where it runs, for the failure tests of the executors (issue 15)."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import ClassVar

from solver import PlyRotation
from solver.studies.variations import rotate_plies


@dataclass(frozen=True)
class FailsAway(PlyRotation):
    """Ply rotation that cannot be analysed at ``bad`` [rad] in any process but ``home`` (so
    the study's checks, run at home, pass and its task fails where it runs)."""

    bad: float = 0.0
    home: int = 0
    kind: ClassVar[str] = "rotate"

    def wing_at(self, wing, value):
        if value == self.bad and os.getpid() != self.home:
            raise FloatingPointError("cannot analyse this point")
        return rotate_plies(wing, value)
