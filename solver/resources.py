"""Memory bounds: what an analysis will need, estimated before anything is allocated, against
what this process may still have (the machine's available memory and the process's own
address-space limit, ``ulimit -v`` / RLIMIT_AS)."""
from __future__ import annotations

import math
import os
import time

from solver.rules import ModelError

MiB = 1024 * 1024

GAUSS_POINTS = 3
"""Strips per element (the element's Gauss stations)."""
DOFS_PER_ELEMENT = 6
V_G_POINTS = 200
"""Reduced frequencies of the V-g grid (solver.stability.flutter)."""
HEADROOM = 1.5
"""Factor on the estimate for temporaries the terms below do not count."""


def analysis_bytes(elements: int, modes: int) -> int:
    """Peak working memory [bytes] of one analysis of a wing of ``elements`` elements with a
    ``modes``-mode flutter basis: sparse K, M and their factorisation, the Lanczos and Arnoldi
    bases, the modes at the strips, one chunk of strip loads (solver.aero.strip), the V-g
    eigen-sets; dense matrices only below the dense limits (200-400 DOFs)."""
    n = DOFS_PER_ELEMENT * elements + 6
    strips = GAUSS_POINTS * elements
    sparse = n * 12 * 8 * 40                    # K, M, A0 (12 x 12 blocks), LU fill, copies
    bases = n * (2 * modes + 40) * 8 * 2        # Lanczos (modes) and Arnoldi (divergence)
    dense = 4 * 400 * 400 * 8                   # the dense paths' (n, n) arrays, at most
    rows = 4 * strips * modes * 8 * 3           # mode rows at the strips, element DOFs, shapes
    loads = 3 * 500_000 * 16                    # one chunk of strip loads (solver.aero.strip)
    vg = V_G_POINTS * modes * modes * 16 * 6    # Q, A, eigenvectors, correlations
    return int(HEADROOM * (sparse + bases + dense + rows + loads + vg))


SAMPLE_SECONDS = 1.0
"""How long a reading of the machine's available memory is used for: reading /proc/meminfo
takes 0.2 ms after an analysis has run (measured), a few percent of a small one, and a study
checks every design."""
_machine_reading: tuple[float, int | None] = (-math.inf, None)


def available_bytes() -> int | None:
    """What this process may still allocate [bytes]: the smaller of the machine's available
    memory (/proc/meminfo, read at most every SAMPLE_SECONDS) and the room left below
    RLIMIT_AS; None where neither is known."""
    global _machine_reading
    now = time.monotonic()
    if now - _machine_reading[0] > SAMPLE_SECONDS:
        _machine_reading = (now, _machine_available())
    limits = [b for b in (_machine_reading[1], _address_space_left()) if b is not None]
    return min(limits) if limits else None


def _machine_available() -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _address_space_left() -> int | None:
    try:
        import resource
    except ImportError:                          # not on this platform
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    return max(soft - _virtual_size(), 0)


def _virtual_size() -> int:
    """This process's address space in use [bytes] (0 where /proc is absent)."""
    try:
        with open(f"/proc/{os.getpid()}/statm", encoding="ascii") as f:
            return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def check_memory(elements: int, modes: int) -> None:
    """Raise :class:`~solver.rules.ModelError` when an analysis of ``elements`` elements and
    ``modes`` modes would need more memory than this process may have (:func:`available_bytes`)."""
    need, have = analysis_bytes(elements, modes), available_bytes()
    if have is not None and need > have:
        raise ModelError(f"{elements} elements with {modes} modes need about {need / MiB:.0f} MiB, "
                         f"but this process may allocate only {have / MiB:.0f} MiB more (free "
                         "memory, or its limit: ulimit -v); use fewer elements or modes",
                         "analysis.modes")
