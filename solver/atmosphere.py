"""The ICAO standard atmosphere (by the ``ambiance`` package): density and speed of sound
at a geometric altitude [m] (ambiance converts it to geopotential), and the Mach number."""
from __future__ import annotations

from functools import lru_cache

from ambiance import Atmosphere

from solver.rules import ModelError

MIN_ALTITUDE = -5000.0
MAX_ALTITUDE = 80000.0
"""The altitudes [m] the standard atmosphere is tabulated for (ambiance's range, rounded in)."""


def _at(altitude: float) -> Atmosphere:
    if not MIN_ALTITUDE <= altitude <= MAX_ALTITUDE:
        raise ModelError(f"must be between {MIN_ALTITUDE:g} and {MAX_ALTITUDE:g} m (the ICAO "
                         f"standard atmosphere), got {altitude:g}", "altitude")
    return Atmosphere(altitude)


@lru_cache(maxsize=256)
def density(altitude: float = 0.0) -> float:
    """Air density [kg/m³] at ``altitude`` [m] (kept: a study asks for the same ones often)."""
    return float(_at(altitude).density[0])


@lru_cache(maxsize=256)
def speed_of_sound(altitude: float = 0.0) -> float:
    """Speed of sound [m/s] at ``altitude`` [m] (kept, as :func:`density`)."""
    return float(_at(altitude).speed_of_sound[0])


def mach(speed_m_s: float, altitude: float = 0.0) -> float:
    """The Mach number of ``speed_m_s`` [m/s] at ``altitude`` [m]."""
    return speed_m_s / speed_of_sound(altitude)
