"""Compare a result dict with its reference: numbers to 1e-9 relative, with an absolute floor
of 1e-12 of the largest magnitude of the same quantity (the same key path, list indices
ignored); the speed of a damping maximum (a margin) to 1e-6 (:data:`LOCATION`); strings,
booleans, nulls and the structure exactly."""
from __future__ import annotations

import re
from typing import Any

RELATIVE = 1e-9
FLOOR = 1e-12
LOCATION = 1e-6
"""Where a smooth maximum lies is fixed only to about √(ε g/g'') (g changes by the square of
the move): its speed moves by ~1e-8 when the matrices move by round-off (a 1e-18 change of M
moved a margin's speed 2.6e-8), while its damping stays to 1e-12. Margin speeds are pinned
to this; their damping to RELATIVE."""
_LOCATIONS = re.compile(r"(margins\[\]\.speed_m_s|margin_speed_m_s)$")
_INDEX = re.compile(r"\[\d+\]")


def _numbers(value: Any, path: str, out: dict[str, float]) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _numbers(v, f"{path}.{k}", out)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _numbers(v, f"{path}[{i}]", out)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        key = _INDEX.sub("[]", path)
        out[key] = max(out.get(key, 0.0), abs(float(value)))


def differences(result: Any, reference: Any) -> list[str]:
    """Every place where ``result`` differs from ``reference``, as readable lines."""
    scale: dict[str, float] = {}
    _numbers(reference, "", scale)
    found: list[str] = []
    _walk(result, reference, "", scale, found)
    return found


def _walk(a: Any, b: Any, path: str, scale: dict[str, float], found: list[str]) -> None:
    number = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
    if number(a) and number(b):
        key = _INDEX.sub("[]", path)
        relative = LOCATION if _LOCATIONS.search(key) else RELATIVE
        tol = max(relative * abs(b), FLOOR * scale.get(key, 0.0))
        if abs(a - b) > tol:
            found.append(f"{path}: {a!r} != {b!r} (tolerance {tol:.3g})")
    elif isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            found.append(f"{path}: keys {sorted(a)} != {sorted(b)}")
        for k in a.keys() & b.keys():
            _walk(a[k], b[k], f"{path}.{k}", scale, found)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            found.append(f"{path}: {len(a)} items != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{path}[{i}]", scale, found)
    elif a != b or type(a) is not type(b):
        found.append(f"{path}: {a!r} != {b!r}")


def with_new_keys(result: Any, reference: Any) -> Any:
    """``reference`` with the dict keys that only ``result`` has added (their values from
    ``result``); ValueError listing them if any shared value differs beyond the tolerance,
    since then the reference must be regenerated, not extended."""
    found = [d for d in differences(result, reference) if ": keys " not in d]
    if found:
        raise ValueError("results differ, not only by new keys:\n" + "\n".join(found))
    return _merge(result, reference)


def _merge(a: Any, b: Any) -> Any:
    if isinstance(a, dict) and isinstance(b, dict):
        return {k: _merge(a[k], b[k]) if k in b else a[k] for k in a}
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [_merge(x, y) for x, y in zip(a, b)]
    return b
