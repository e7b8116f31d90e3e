"""Tailoring: maximise a speed over the design variables, with a coarse global stage and a
gradient stage driven by the analytic sensitivities (``docs/formulation.md`` §12.6).

Objectives (:data:`OBJECTIVES`): ``min-speed`` maximises min(V_d, V_f), ``flutter-speed`` V_f,
``divergence-speed`` V_d; a speed with nothing in the searched range counts as the range's
top (``[analysis] max_speed``). Constraints (:class:`Constraint`): mass ≤ M, V_d ≥ X, V_f ≥ X
(and the other senses), bounds on every variable; symmetric and balanced laminates are ties
between plies (:func:`~solver.design.variables.ply_variables`).

**The non-smooth min.** min(V_d, V_f) has a kink where V_d and V_f meet, and V_f is itself the
lowest of the branches' onsets, which switch as the design moves (mode switches). Both are
handled by the bound (epigraph) formulation: maximise t subject to t ≤ V_d(x) and t ≤ V_j(x)
for the first onset V_j of every branch, each constraint smooth where it exists. The onsets are
sorted by speed, so the constraint vector stays continuous when branches swap, and a branch
with no onset in range contributes the range's top. SLSQP then meets the kink exactly, which a
smooth aggregate (KS) would only approach from below. A hump that appears between iterates
makes its constraint jump; SLSQP's line search rejects the step.

**The global stage.** The landscape has several maxima (the rotation study shows them). First
a scan: the common rotation of every angle variable over its range at ``scan_step`` (the
paper's orientation study when the variable is the rotation), or the common scale of every
thickness, plus ``samples`` random designs; then SLSQP from the best ``starts`` distinct points.
Both stages run their populations on a study executor (:mod:`solver.studies.executor`).
"""
from __future__ import annotations

import math
import time
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from solver import rules
from solver.analysis import Analysis, Stages
from solver.design.sensitivity import sensitivities
from solver.design.variables import DesignSpace
from solver.rules import ModelError
from solver.studies.executor import Executor, Failed, Serial, run_tasks

OBJECTIVES = ("min-speed", "flutter-speed", "divergence-speed")
QUANTITIES = {"mass": "kg", "divergence": "m/s", "flutter": "m/s"}
FEASIBLE = 1e-6
"""A constraint is met when violated by less than this, relative to its bound."""
TIE = 1e-9
"""Objectives this close (relative) are the same optimum: the first run reaching it is reported."""


class OptimizationError(ValueError):
    """A design the optimiser reached cannot be analysed (e.g. its covers overlap)."""


@dataclass(frozen=True)
class Constraint:
    """``quantity`` ("mass" [kg], "divergence" | "flutter" [m/s]) ``sense`` ("<=" | ">=")
    ``value``."""

    quantity: str
    sense: str
    value: float

    def __post_init__(self) -> None:
        rules.choice(self.quantity, "quantity", tuple(QUANTITIES))
        rules.choice(self.sense, "sense", ("<=", ">="))
        object.__setattr__(self, "value", rules.number(self.value, "value", gt=0))

    @classmethod
    def parse(cls, text: str) -> Constraint:
        """``"mass<=300"``, ``"divergence>=400"``; ValueError saying what is wrong."""
        for sense in ("<=", ">="):
            if sense in text:
                name, _, number = text.partition(sense)
                try:
                    value = float(number)
                except ValueError:
                    raise ValueError(f"{text!r}: {number.strip()!r} is not a number") from None
                try:
                    return cls(name.strip(), sense, value)
                except ModelError as err:
                    raise ValueError(f"{text!r}: {err.message}") from None
        raise ValueError(f"{text!r}: expected QUANTITY<=VALUE or QUANTITY>=VALUE, QUANTITY one of "
                         f"{', '.join(QUANTITIES)} (e.g. mass<=300)")

    def __str__(self) -> str:
        return f"{self.quantity} {self.sense} {self.value:g} {QUANTITIES[self.quantity]}"


@dataclass(frozen=True)
class Problem:
    """Maximise ``objective`` (:data:`OBJECTIVES`) over ``space`` subject to ``constraints``."""

    space: DesignSpace
    objective: str = "min-speed"
    constraints: tuple[Constraint, ...] = ()

    def __post_init__(self) -> None:
        rules.choice(self.objective, "objective", OBJECTIVES)

    @property
    def top(self) -> float:
        """The searched range's top [m/s]: a speed with none below it counts as this."""
        return self.space.wing.analysis.max_speed


@dataclass(frozen=True)
class Point:
    """One design ``x`` (n,) and what it gives: the objective [m/s], V_d and V_f [m/s] (None:
    none in range), mass [kg], ``speeds`` the objective's constraint speeds [m/s] (V_d and/or
    the sorted branch onsets, capped at the range's top), ``branches`` the branch (0-based, -1
    for V_d or a missing onset) of each speed, ``margins`` the user's constraints as relative
    margins (≥ 0 when met)."""

    x: np.ndarray
    objective_m_s: float
    divergence_m_s: float | None
    flutter_m_s: float | None
    mass_kg: float
    speeds: np.ndarray
    branches: tuple[int, ...]
    margins: np.ndarray

    @property
    def violation(self) -> float:
        """The largest relative violation of the user's constraints (0 when all are met)."""
        return float(max(0.0, -self.margins.min())) if len(self.margins) else 0.0

    @property
    def feasible(self) -> bool:
        return self.violation <= FEASIBLE


@dataclass(frozen=True)
class Iteration:
    """One SLSQP iteration of start ``start``: the design's objective, V_d, V_f [m/s], mass [kg],
    the largest relative constraint violation and the step ‖Δu‖∞ as a fraction of the bounds."""

    start: int
    iteration: int
    objective_m_s: float
    divergence_m_s: float | None
    flutter_m_s: float | None
    mass_kg: float
    violation: float
    step: float


@dataclass(frozen=True)
class LocalRun:
    """The gradient stage from one start: its first and last points, SLSQP's iterations,
    evaluations (analyses, with gradients), success flag and message, and the history."""

    start: int
    first: Point
    last: Point
    iterations: int
    evaluations: int
    gradients: int
    converged: bool
    message: str
    history: tuple[Iteration, ...]


@dataclass(frozen=True)
class OptimizationResult:
    """What :func:`optimize` found: the ``initial`` design's point; the global stage's ``line``
    (the common line, its parameter ``line_values`` described by ``line_label``) and random
    ``samples`` (designs that are not valid wings left out); the gradient stage's ``runs``;
    the ``best`` point and the run it came from (``best_run``; None when no run improved on
    the scan); the wall time [s]."""

    problem: Problem
    initial: Point
    line: tuple[Point, ...]
    line_values: np.ndarray
    line_label: str
    samples: tuple[Point, ...]
    runs: tuple[LocalRun, ...]
    best: Point
    best_run: int | None
    wall_time_s: float
    notes: tuple[str, ...] = field(default=())

    @property
    def scan(self) -> tuple[Point, ...]:
        """Every point of the global stage: the initial design, the line, the samples."""
        return (self.initial,) + self.line + self.samples

    @property
    def iterations(self) -> int:
        """SLSQP iterations of the run that gave the best point (0: the scan's point)."""
        return 0 if self.best_run is None else self.runs[self.best_run].iterations

    @property
    def converged(self) -> bool:
        """Whether that run converged (SLSQP's own test); the scan's point counts as not."""
        return self.best_run is not None and self.runs[self.best_run].converged

    @property
    def evaluations(self) -> int:
        """Analyses in all: the scan's and every run's."""
        return len(self.scan) + sum(r.evaluations for r in self.runs)


# ----------------------------------------------------------------------------- evaluating

def _speeds(problem: Problem, a: Analysis) -> tuple[np.ndarray, tuple[int, ...]]:
    """The objective's speeds [m/s] (capped at the top) and their branches (-1: V_d or none)."""
    top = problem.top
    speeds: list[float] = []
    branches: list[int] = []
    if problem.objective != "flutter-speed":
        speeds.append(top if a.divergence is None else min(a.divergence.speed_m_s, top))
        branches.append(-1)
    if problem.objective != "divergence-speed":
        m = len(a.modes) if a.modes is not None else 1
        onsets: dict[int, float] = {}
        for c in (a.solution.crossings if a.solution is not None else ()):
            if c.onset and c.branch not in onsets:
                onsets[c.branch] = min(c.speed_m_s, top)
        if a.modes is None and a.flutter is not None:            # no stiffness: 0 m/s
            onsets[0] = a.flutter.speed_m_s
        ordered = sorted(onsets.items(), key=lambda kv: kv[1])[:m]
        speeds += [v for _, v in ordered] + [top] * (m - len(ordered))
        branches += [b for b, _ in ordered] + [-1] * (m - len(ordered))
    return np.array(speeds), tuple(branches)


def _measure(problem: Problem, constraint: Constraint, a: Analysis) -> float:
    if constraint.quantity == "mass":
        return a.mass
    found = a.divergence if constraint.quantity == "divergence" else a.flutter
    return problem.top if found is None else min(found.speed_m_s, problem.top)


def _margins(problem: Problem, a: Analysis) -> np.ndarray:
    """The user's constraints as relative margins (k,), ≥ 0 when met."""
    out = []
    for c in problem.constraints:
        value = _measure(problem, c, a)
        out.append((c.value - value if c.sense == "<=" else value - c.value) / c.value)
    return np.array(out)


def objective_value(problem: Problem, a: Analysis) -> float:
    """The objective [m/s] of an analysis: the lowest of the objective's speeds, each capped
    at the searched range's top."""
    return float(_speeds(problem, a)[0].min())


def point(problem: Problem, x, stages: Stages) -> Point:
    """Analyse the design ``x`` of ``problem``; :class:`OptimizationError` if it is not a valid
    wing."""
    x = np.asarray(x, dtype=float)
    try:
        wing = problem.space.wing_at(x)
    except ModelError as err:
        raise OptimizationError(f"the design is not a valid wing: {err}") from None
    a = stages.analyze(wing)
    speeds, branches = _speeds(problem, a)
    return Point(x, float(speeds.min()), None if a.divergence is None else a.divergence.speed_m_s,
                 None if a.flutter is None else a.flutter.speed_m_s, a.mass, speeds, branches,
                 _margins(problem, a))


class _Evaluator:
    """Points and gradients of designs of one problem, kept for the last few designs."""

    def __init__(self, problem: Problem, stages: Stages | None = None, size: int = 8):
        self.problem = problem
        self.stages = stages or Stages()
        self._points: OrderedDict[bytes, Point] = OrderedDict()
        self._grads: OrderedDict[bytes, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self.size = size
        self.evaluations = self.gradients = 0

    def _keep(self, store: OrderedDict, key: bytes, value) -> None:
        store[key] = value
        if len(store) > self.size:
            store.popitem(last=False)

    def point(self, x: np.ndarray) -> Point:
        key = x.tobytes()
        if key not in self._points:
            self.evaluations += 1
            self._keep(self._points, key, point(self.problem, x, self.stages))
        return self._points[key]

    def gradient(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """d(speeds)/dx (s, n) and d(margins)/dx (k, n) at ``x``."""
        key = x.tobytes()
        if key not in self._grads:
            self.gradients += 1
            self._keep(self._grads, key, self._gradient(x))
        return self._grads[key]

    def _gradient(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = self.point(x)
        s = sensitivities(self.problem.space, x, stages=self.stages, branches=True)
        n, top = self.problem.space.n, self.problem.top
        by_branch = {f.branch: f.gradient for f in s.onsets}
        rows = []
        for speed, branch in zip(p.speeds, p.branches):
            if speed >= top:
                rows.append(np.zeros(n))
            elif branch < 0:
                rows.append(s.divergence.gradient if s.divergence is not None else np.zeros(n))
            else:
                rows.append(by_branch.get(branch, np.zeros(n)))
        margins = []
        for c in self.problem.constraints:
            if c.quantity == "mass":
                g = s.mass_gradient
            else:
                found = s.divergence if c.quantity == "divergence" else s.flutter
                g = np.zeros(n) if found is None or found.speed_m_s >= top else found.gradient
            margins.append((-g if c.sense == "<=" else g) / c.value)
        return np.array(rows).reshape(len(rows), n), np.array(margins).reshape(len(margins), n)


# ----------------------------------------------------------------------------- the stages

class PointsTask:
    """The points of some designs (the executor's unit of work: chunks of indices into
    ``designs``), sharing one :class:`Stages`."""

    def __init__(self, problem: Problem, designs: np.ndarray):
        self.problem, self.designs = problem, np.asarray(designs, dtype=float)
        self._stages: Stages | None = None

    def __getstate__(self) -> dict:
        return {"problem": self.problem, "designs": self.designs, "_stages": None}

    def __call__(self, indices: Sequence[float]) -> list[Point | None]:
        if self._stages is None:
            self._stages = Stages()
        out: list[Point | None] = []
        for i in indices:
            try:
                out.append(point(self.problem, self.designs[int(i)], self._stages))
            except OptimizationError:
                out.append(None)                   # not a valid wing: left out of the scan
        return out


class LocalTask:
    """SLSQP from some of ``starts`` (chunks of indices), at most ``max_iterations`` each."""

    def __init__(self, problem: Problem, starts: np.ndarray, max_iterations: int):
        self.problem, self.starts, self.max_iterations = problem, starts, max_iterations

    def __call__(self, indices: Sequence[float]) -> list[LocalRun]:
        return [local_run(self.problem, self.starts[int(i)], int(i), self.max_iterations)
                for i in indices]


def local_run(problem: Problem, x0, start: int = 0, max_iterations: int = 60,
              stages: Stages | None = None) -> LocalRun:
    """The gradient stage (SLSQP on the bound formulation, in variables scaled to [0, 1]) from
    ``x0``."""
    space = problem.space
    lo, hi = space.bounds
    span = hi - lo
    top = problem.top
    ev = _Evaluator(problem, stages)

    def design(z: np.ndarray) -> np.ndarray:
        return lo + np.clip(z[:-1], 0.0, 1.0) * span

    def rows(z):
        p = ev.point(design(z))
        return np.concatenate([(p.speeds - z[-1] * top) / top, p.margins])

    def jac(z):
        ds, dm = ev.gradient(design(z))
        rows_s = np.hstack([ds * span / top, -np.ones((ds.shape[0], 1))])
        rows_m = np.hstack([dm * span, np.zeros((dm.shape[0], 1))])
        return np.vstack([rows_s, rows_m])

    first = ev.point(np.asarray(x0, dtype=float))
    z0 = np.r_[(first.x - lo) / span, first.objective_m_s / top]
    history: list[Iteration] = []
    last_u = [z0[:-1].copy()]

    def record(zk: np.ndarray) -> None:
        p = ev.point(design(zk))
        history.append(Iteration(start, len(history) + 1, p.objective_m_s, p.divergence_m_s,
                                 p.flutter_m_s, p.mass_kg, p.violation,
                                 float(np.abs(zk[:-1] - last_u[0]).max())))
        last_u[0] = zk[:-1].copy()

    try:
        res = minimize(lambda z: -z[-1], z0, jac=lambda z: np.r_[np.zeros(len(z) - 1), -1.0],
                       method="SLSQP", bounds=[(0.0, 1.0)] * space.n + [(0.0, 1.0)],
                       constraints=[{"type": "ineq", "fun": rows, "jac": jac}],
                       callback=record, options={"maxiter": max_iterations, "ftol": 1e-9})
    except ValueError as err:       # a design SLSQP tried cannot be analysed or differentiated
        last = ev.point(lo + last_u[0] * span)
        return LocalRun(start, first, last, len(history), ev.evaluations, ev.gradients, False,
                        f"stopped: {err}", tuple(history))
    last = ev.point(design(res.x))
    return LocalRun(start, first, last, int(res.nit), ev.evaluations, ev.gradients,
                    bool(res.success), str(res.message), tuple(history))


@dataclass(frozen=True)
class Scan:
    """The global stage's designs (p, n): the initial design, ``line`` designs on the common
    line (parameter ``values``, described by ``label``), then random samples."""

    designs: np.ndarray
    line: int
    values: np.ndarray
    label: str


def scan_designs(space: DesignSpace, scan_step: float, samples: int, seed: int = 0) -> Scan:
    """The initial design; the common line: every angle variable moved together over its range
    at ``scan_step`` [rad] (for rotations, the paper's orientation study), or with no angle
    variable every thickness scaled together over its range (11 points); ``samples`` random
    designs (seeded)."""
    lo, hi = space.bounds
    span = hi - lo
    x0 = space.x0
    u0 = (x0 - lo) / span
    angles = np.array([v.is_angle for v in space.variables])
    line = angles if angles.any() else ~angles
    count = max(2, int(round(float(span[line].max()) / scan_step)) + 1) if angles.any() else 11
    t = np.linspace(0.0, 1.0, count)
    designs = [x0] + [lo + np.where(line, ti, u0) * span for ti in t]
    j = int(np.flatnonzero(line)[0])
    v = space.variables[j]
    xs = lo[j] + t * span[j]
    if not v.is_angle:
        values, label = xs / x0[j], "thickness / the file's thickness"
    elif v.offset:
        values, label = np.degrees(xs), "common rotation of the plies (deg)"
    else:
        values, label = np.degrees(xs - x0[j]), "rotation of every varied ply from the file's (deg)"
    rng = np.random.default_rng(seed)
    designs += [lo + rng.random(space.n) * span for _ in range(samples)]
    return Scan(np.array(designs), count, values, label)


def _starts(points: Sequence[Point], space: DesignSpace, count: int) -> list[Point]:
    """The best ``count`` points, feasible first, at least 10 % of the range apart (∞-norm)."""
    lo, hi = space.bounds
    ranked = sorted(points, key=lambda p: (not p.feasible, -p.objective_m_s, p.violation))
    chosen: list[Point] = []
    for p in ranked:
        u = (p.x - lo) / (hi - lo)
        if all(np.abs(u - (c.x - lo) / (hi - lo)).max() >= 0.1 for c in chosen):
            chosen.append(p)
        if len(chosen) == count:
            break
    return chosen


def optimize(problem: Problem, *, scan_step: float = math.radians(1.0), samples: int | None = None,
             starts: int = 3, max_iterations: int = 60, executor: Executor | None = None,
             progress: Callable[[str, int, int], None] | None = None, seed: int = 0
             ) -> OptimizationResult:
    """Scan, then SLSQP from the best ``starts`` distinct scan points; see the module docstring.

    ``samples`` random designs join the scan (default: none for one variable, 16 otherwise);
    ``executor`` runs both populations (default: this process); ``progress(stage, done,
    total)`` follows them ("scan", "gradient"); ``seed`` seeds the random samples.
    """
    t0 = time.perf_counter()
    executor = executor or Serial()
    space = problem.space
    samples = (0 if space.n == 1 else 16) if samples is None else samples
    scan = scan_designs(space, scan_step, samples, seed)
    found = _population(executor, PointsTask(problem, scan.designs), len(scan.designs), "scan",
                        progress)
    lost = sum(isinstance(p, Failed) for p in found)
    found = [None if isinstance(p, Failed) else p for p in found]   # left out, as invalid designs
    initial = found[0]
    if initial is None:
        raise OptimizationError("the initial design cannot be analysed")
    on_line = [(p, v) for p, v in zip(found[1:1 + scan.line], scan.values) if p is not None]
    line = tuple(p for p, _ in on_line)
    sampled = tuple(p for p in found[1 + scan.line:] if p is not None)
    valid = (initial,) + line + sampled
    begin = _starts(valid, space, starts)
    run_task = LocalTask(problem, np.array([p.x for p in begin]), max_iterations)
    runs = _population(executor, run_task, len(begin), "gradient", progress)
    broken = [(k, r) for k, r in enumerate(runs) if isinstance(r, Failed)]
    if broken:
        k, r = broken[0]
        raise OptimizationError(f"gradient run {k + 1} failed (also when retried): {r.error}")
    candidates = [(r.last, i) for i, r in enumerate(runs)] + [(p, None) for p in valid]
    feasible = [c for c in candidates if c[0].feasible] or candidates
    top = max(c[0].objective_m_s for c in feasible)
    # the first (a run before the scan, the best start first) of those equal to round-off
    best, best_run = next(c for c in feasible if c[0].objective_m_s >= top * (1 - TIE))
    notes = []
    if lost:
        were = "s were" if lost != 1 else " was"
        notes.append(f"{lost} scan design{were} left out: the analysis failed, also when retried")
    if best_run is None:
        notes.append("no gradient run improved on the best scan point")
    if not best.feasible:
        notes.append(f"no design met every constraint (the best violates one by "
                     f"{best.violation:.2%})")
    return OptimizationResult(problem, initial, line, np.array([v for _, v in on_line]),
                              scan.label, sampled, tuple(runs), best, best_run,
                              time.perf_counter() - t0, tuple(notes))


def _population(executor: Executor, task, count: int, stage: str, progress) -> list:
    """``task`` over indices 0..count-1 on ``executor``, results in order (a
    :class:`~solver.studies.executor.Failed` where a task failed, also when retried)."""
    done = 0

    def finished(indices: list[int], results: list) -> None:
        nonlocal done
        done += len(indices)
        if progress:
            progress(stage, done, count)

    return run_tasks(executor, task, [float(i) for i in range(count)], finished)
