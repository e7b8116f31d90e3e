"""Every sample's JSON (V-g and p-k) and a short rotation study equal their reference files
(1e-9 relative, absolute floor 1e-12 of the quantity's largest value; ``compare.py``).

The references change only on purpose: see the regeneration policy in ``docs/testing.md``.
"""
from __future__ import annotations

import json

import pytest
from regression_cases import REFERENCE, cases
from regression_compare import differences

CASES = cases()


def test_every_case_has_a_reference_and_back():
    assert {p.stem for p in REFERENCE.glob("*.json")} == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_result_equals_reference(name):
    reference = json.loads((REFERENCE / f"{name}.json").read_text(encoding="utf-8"))
    result = json.loads(json.dumps(CASES[name]()))
    assert differences(result, reference) == []


def test_the_comparison_catches_a_change():
    ref = {"a": [1.0, 2.0], "b": "x", "c": None}
    assert differences({"a": [1.0, 2.0 + 1e-12], "b": "x", "c": None}, ref) == []
    assert differences({"a": [1.0, 2.0 + 1e-6], "b": "x", "c": None}, ref)
    assert differences({"a": [1.0, 2.0], "b": "y", "c": None}, ref)
    assert differences({"a": [1.0, 2.0], "b": "x", "c": 0.0}, ref)
    # the floor: round-off on a value that is zero in exact arithmetic
    assert differences({"k": [1e6, 4.6e-15]}, {"k": [1e6, 0.0]}) == []


def test_a_margin_speed_is_pinned_to_its_conditioning():
    """A maximum's speed to 1e-6 (its location is fixed only to √ε), its damping to 1e-9."""
    ref = {"margins": [{"speed_m_s": 150.0, "least_damping": -0.02}], "points": [
        {"margin_speed_m_s": 150.0, "flutter_speed_m_s": 200.0}]}
    moved = {"margins": [{"speed_m_s": 150.0 * (1 + 3e-8), "least_damping": -0.02}], "points": [
        {"margin_speed_m_s": 150.0 * (1 + 3e-8), "flutter_speed_m_s": 200.0}]}
    assert differences(moved, ref) == []
    far = {"margins": [{"speed_m_s": 150.0 * (1 + 3e-6), "least_damping": -0.02}], "points": [
        {"margin_speed_m_s": 150.0, "flutter_speed_m_s": 200.0 * (1 + 3e-8)}]}
    assert len(differences(far, ref)) == 2
