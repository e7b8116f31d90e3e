"""Where the answers hold: Mach numbers of the critical speeds against the range of the
aerodynamic theory that computed them.

Strip theory (Theodorsen's two-dimensional aerodynamics, docs/aerodynamics.md) is
incompressible; with ``[flow] mach`` > 0 its lift slope carries the Prandtl–Glauert factor
1/√(1 − M²) of that one Mach number. The doublet lattice is compressible, at the flow's Mach
number. Either way the aerodynamics hold at the Mach number they were computed for: a
critical speed at another Mach number rests on the wrong compressibility (1.048 at Mach 0.3,
1.25 at Mach 0.6 against incompressible, unbounded at Mach 1), and above Mach 1 the flow is
supersonic and no theory here applies. ``wingviz analyze --match-mach`` iterates the flow's
Mach number to the flutter speed's. The speed of sound is the flow's
(:attr:`solver.model.Flow.speed_of_sound`: the ICAO atmosphere at ``[flow] altitude``, or at
sea level).
"""
from __future__ import annotations

from solver.model import Flow

INCOMPRESSIBLE_MACH = 0.3
"""A speed whose Mach number differs from the one its aerodynamics were computed at by more
than this gets a note (Prandtl–Glauert's factor changes by 5 % from Mach 0 to 0.3)."""

SONIC_MACH = 1.0
"""Above this Mach number a speed is outside the theory: it is not a flutter or divergence
speed of the wing, only of the subsonic model."""

OUTSIDE = "outside the theory"
"""The words every display puts next to a speed above :data:`SONIC_MACH`."""


def speed_of_sound(flow: Flow) -> float:
    """The speed of sound [m/s] that every Mach number of a wing in ``flow`` uses."""
    return flow.speed_of_sound


def outside_theory(mach: float) -> bool:
    """Whether a speed of Mach ``mach`` lies outside the (subsonic) theory."""
    return mach > SONIC_MACH


OFF_DESIGN = "off-design"
""":func:`mach_verdict` of a subsonic speed whose compressibility is not in the answer."""


def mach_verdict(mach: float, aero_mach: float) -> str:
    """How a speed of Mach ``mach`` stands to aerodynamics computed at Mach ``aero_mach``:
    :data:`OUTSIDE` above :data:`SONIC_MACH`, :data:`OFF_DESIGN` more than
    :data:`INCOMPRESSIBLE_MACH` from ``aero_mach``, else "" (it holds)."""
    if outside_theory(mach):
        return OUTSIDE
    return OFF_DESIGN if abs(mach - aero_mach) > INCOMPRESSIBLE_MACH else ""


def aero_text(model: str, aero_mach: float) -> str:
    """What aerodynamics a speed rests on, e.g. "incompressible strip theory"."""
    if model == "strip" and aero_mach == 0:
        return "incompressible strip theory"
    return f"{'strip theory' if model == 'strip' else model} at Mach {aero_mach:g}"


def atmosphere_text(flow: Flow) -> str:
    """Which atmosphere the Mach numbers refer to, e.g. "ISA sea level"."""
    return "ISA sea level" if not flow.altitude else f"ISA {flow.altitude:g} m"


def _prandtl_glauert(mach: float) -> float:
    return 1.0 / (1.0 - min(mach, 0.999) ** 2) ** 0.5


def speed_note(what: str, speed_m_s: float, flow: Flow, model: str = "strip") -> str | None:
    """The validity note on ``what`` (e.g. "V_f") at ``speed_m_s`` [m/s] in ``flow`` whose
    aerodynamics (``model``: "strip", "dlm", ...) were computed at ``flow.mach``; None when
    the speed's Mach number is within :data:`INCOMPRESSIBLE_MACH` of it."""
    mach = speed_m_s / speed_of_sound(flow)
    verdict = mach_verdict(mach, flow.mach)
    if not verdict:
        return None
    head = f"validity: {what} = {speed_m_s:.4g} m/s is Mach {mach:.2f} ({atmosphere_text(flow)})"
    if verdict == OUTSIDE:
        return f"{head}: supersonic, {OUTSIDE}; no prediction for the wing"
    at = aero_text(model, flow.mach)
    change = _prandtl_glauert(mach) / _prandtl_glauert(flow.mach)
    more = "raise" if change > 1 else "lower"
    return (f"{head}, but the aerodynamics are {at}: compressibility at Mach {mach:.2f} would "
            f"{more} the aerodynamic forces by about {100 * abs(change - 1):.0f} % "
            "(Prandtl–Glauert); for a consistent answer set [flow] mach, or use "
            "--match-mach with [flow] altitude")
