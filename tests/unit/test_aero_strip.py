"""Swept-strip coefficients of Eq. (18) in solver.aero.

Sources: Theodorsen, NACA Rep. 496 (1935), in the form of Bisplinghoff, Ashley & Halfman,
*Aeroelasticity* (1955), Eq. (5-308); Barmby, Cunningham & Garrick, NACA Rep. 1014 and Yates,
NACA RM L57L10 as implemented in NASA program FLUTTER (LAR-10199); the derivation in
docs/aerodynamics.md. The steady thin-airfoil check solves the normal-plane problem with a
discrete-vortex method written here (not the formulas under test).

Tolerances: closed-form identities to round-off (rtol 1e-12); the k -> 0 limit to 1e-5 (the
error is O(k ln k) at k = 1e-7); the discrete-vortex solution to 1e-5 of the load scale (its
moment error is O(1/N^2), about 3e-6 at N = 400; its lift is exact).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.special import hankel2

from solver.aero.strip_theory import (
    COEFFICIENT_NAMES,
    downwash_point,
    steady_strip_coefficients,
    strip_coefficients,
)

RHO = 1.225


def theodorsen_loads(k, b, a, h, alpha, V=60.0):
    """Typical-section lift (up) and moment (nose up, about the axis at a) of BAH Eq. (5-308)
    for harmonic h (down) and alpha (nose up) amplitudes; C(k) from scipy's Hankel functions."""
    c = hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))
    w = k * V / b
    hd, hdd, ad, add = 1j * w * h, -w ** 2 * h, 1j * w * alpha, -w ** 2 * alpha
    q = hd + V * alpha + b * (0.5 - a) * ad
    lift = np.pi * RHO * b ** 2 * (hdd + V * ad - b * a * add) + 2 * np.pi * RHO * V * b * c * q
    moment = (np.pi * RHO * b ** 2 * (b * a * hdd - V * b * (0.5 - a) * ad
                                      - b ** 2 * (0.125 + a ** 2) * add)
              + 2 * np.pi * RHO * V * b ** 2 * (a + 0.5) * c * q)
    return lift, moment, w


@pytest.mark.parametrize("a", [-0.45, 0.0, 0.3])
@pytest.mark.parametrize("k", [0.02, 0.3, 1.0, 3.0])
def test_unswept_equals_theodorsen(a, k):
    b = 0.8
    w_up, tau = 0.01 + 0.02j, 0.003 - 0.001j
    lift, moment, omega = theodorsen_loads(k, b, a, -w_up, tau)
    co = strip_coefficients(k, b, a, -0.5, 2 * np.pi, 0.0)
    assert np.allclose(RHO * omega ** 2 * (co[0] * w_up + co[1] * tau), lift, rtol=1e-12)
    assert np.allclose(RHO * omega ** 2 * (co[4] * w_up + co[5] * tau), moment, rtol=1e-12)
    assert np.all(co[[2, 3, 6, 7]] == 0)          # no spanwise-derivative terms without sweep


def test_slope_terms_are_convected_plunge():
    """theta enters only through V_s w' added to the plunge velocity: L_theta = -i (b T/k) L_w."""
    k = np.array([0.05, 0.4, 2.0])[:, None]
    b, a, sweep = np.array([0.5, 1.1, 0.7]), np.array([-0.2, 0.1, 0.4]), np.radians([-30, 15, 45])
    co = strip_coefficients(k, b, a, -0.4, 5.5, sweep)
    factor = -1j * b * np.tan(sweep) / k
    assert np.allclose(co[2], factor * co[0], rtol=1e-12)
    assert np.allclose(co[6], factor * co[4], rtol=1e-12)


def test_downwash_point():
    assert downwash_point(-0.5, 2 * np.pi) == pytest.approx(0.5)
    assert np.allclose(downwash_point([-0.5, -0.4], [2 * np.pi, 0.8 * 2 * np.pi]), [0.5, 0.4])


CASES = [  # b [m], a, a_c, c_la [1/rad], sweep [rad]
    (0.9, -0.2, -0.5, 2 * np.pi, np.radians(-30)),
    (0.6, 0.1, -0.45, 5.2, np.radians(20)),
    (1.3, 0.35, -0.55, 4.0, np.radians(45)),
    (0.8, -0.5, -0.5, 2 * np.pi, 0.0),
]


@pytest.mark.parametrize("b, a, a_c, cla, sweep", CASES)
def test_steady_limit_of_unsteady(b, a, a_c, cla, sweep):
    """k -> 0 with rho omega^2 / k^2 = rho V^2 cos^2 / b^2 fixed gives the steady coefficients."""
    k = 1e-7
    unsteady = strip_coefficients(k, b, a, a_c, cla, sweep) * k ** 2 * np.cos(sweep) ** 2 / b ** 2
    steady = steady_strip_coefficients(b, a, a_c, cla, sweep)
    scale = np.array([1, 1, 1, b, b, b, b, b * b]) * cla * b
    assert np.all(np.abs(unsteady - steady) <= 1e-5 * scale)
    assert steady[0] == 0 and steady[4] == 0


@pytest.mark.parametrize("b, a, a_c, cla, sweep", CASES)
def test_steady_swept_lift_and_moment(b, a, a_c, cla, sweep):
    """L = q c c_la [tau cos^2 - w' sin cos + b (d - a) sin cos tau'],
    M = e L - 2 pi q b^3 d sin cos tau' (docs/aerodynamics.md section 7)."""
    V, tau, slope, twist_rate = 70.0, 0.02, -0.01, 0.004
    q, c, e, d = 0.5 * RHO * V ** 2, 2 * b, b * (a - a_c), a_c + cla / (2 * np.pi)
    sn, cs = np.sin(sweep), np.cos(sweep)
    lift = q * c * cla * (tau * cs ** 2 - slope * sn * cs + b * (d - a) * sn * cs * twist_rate)
    moment = e * lift - 2 * np.pi * q * b ** 3 * d * sn * cs * twist_rate
    co = steady_strip_coefficients(b, a, a_c, cla, sweep)
    motion = np.array([0.0, tau, slope, twist_rate])
    assert RHO * V ** 2 * co[:4] @ motion == pytest.approx(lift, rel=1e-12)
    assert RHO * V ** 2 * co[4:] @ motion == pytest.approx(moment, rel=1e-12, abs=1e-12)


def discrete_vortex_loads(b, a, v_n, downwash, n=400):
    """Steady 2-D thin-airfoil lift and moment (about x = a b, nose up) per unit span for the
    upward fluid velocity ``downwash(xi)`` the surface demands (xi aft of midchord): vortices
    at the panel quarter points, flow tangency at the three-quarter points."""
    edges = np.linspace(-b, b, n + 1)
    xv = edges[:-1] + 0.25 * np.diff(edges)
    xc = edges[:-1] + 0.75 * np.diff(edges)
    influence = -1.0 / (2 * np.pi * (xc[:, None] - xv[None, :]))   # clockwise vortex: down aft
    gamma = np.linalg.solve(influence, downwash(xc))
    return RHO * v_n * gamma.sum(), RHO * v_n * (gamma * (a * b - xv)).sum()


@pytest.mark.parametrize("sweep", np.radians([-35.0, 0.0, 25.0, 50.0]))
@pytest.mark.parametrize("a", [-0.3, 0.2])
def test_steady_loads_match_thin_airfoil_theory(sweep, a):
    """The swept strip in steady flow is a 2-D airfoil in V_n whose surface demands the
    vertical velocity V_n dz/dxi + V_s dz/dx, z = w - (xi - a b) tau: the twist rate acts as a
    parabolic camber. The loads of that problem must equal the steady coefficients (2-D c_la and
    a_c): this pins the V_n V_s tau' terms (none in L beyond the circulatory one; the camber
    couple -pi rho V_n V_s b^3 tau'/2 in M)."""
    b, V = 0.75, 50.0
    v_n, v_s = V * np.cos(sweep), V * np.sin(sweep)
    co = steady_strip_coefficients(b, a, -0.5, 2 * np.pi, sweep)
    for tau, slope, rate in [(0.01, 0.0, 0.0), (0.0, 0.02, 0.0), (0.0, 0.0, 0.05)]:
        lift, moment = discrete_vortex_loads(
            b, a, v_n, lambda xi: -v_n * tau + v_s * (slope - (xi - a * b) * rate))
        motion = np.array([0.0, tau, slope, rate])
        scale = RHO * V ** 2 * b * 0.05
        assert RHO * V ** 2 * co[:4] @ motion == pytest.approx(lift, abs=1e-5 * scale)
        assert RHO * V ** 2 * co[4:] @ motion == pytest.approx(moment, abs=1e-5 * scale * b)


def test_shapes_and_broadcasting():
    k = np.array([0.1, 0.5, 1.0])[:, None]
    ns = 5
    b, a = np.linspace(0.5, 1.0, ns), np.linspace(-0.3, 0.2, ns)
    co = strip_coefficients(k, b, a, -0.5, 2 * np.pi, np.radians(20))
    assert co.shape == (8, 3, ns) and co.dtype == complex
    single = strip_coefficients(0.5, b[2], a[2], -0.5, 2 * np.pi, np.radians(20))
    assert single.shape == (8,)
    assert np.allclose(co[:, 1, 2], single, rtol=1e-14)
    steady = steady_strip_coefficients(b, a, -0.5, 2 * np.pi, np.radians(20))
    assert steady.shape == (8, ns) and steady.dtype == float
    assert len(COEFFICIENT_NAMES) == 8


@pytest.mark.parametrize("kwargs, match", [
    (dict(k_loc=0.0), "k_loc"), (dict(k_loc=-0.1), "k_loc"), (dict(b=0.0), "semichord"),
    (dict(sweep=np.pi / 2), "sweep"), (dict(lift_slope=0.0), "lift_slope"),
    (dict(a=np.nan), "a must be finite"),
])
def test_bad_input_rejected(kwargs, match):
    args = dict(k_loc=0.3, b=0.5, a=0.0, a_c=-0.5, lift_slope=2 * np.pi, sweep=0.2) | kwargs
    with pytest.raises(ValueError, match=match):
        strip_coefficients(**args)


def test_grouped_and_per_strip_generalised_forces_agree():
    """Issue 11, D13: strips that share their coefficients (a uniform segment) use k-free
    group products; a tapered wing tests the strip loads per k. Both give the same Q(k)."""
    import dataclasses

    import numpy as np

    from solver import Stages, load_wing
    from solver.aero.strip import ModalStrips
    from wingviz.samples import find_sample

    for name, grouped in (("goland", True), ("box_beam_ud", True), ("builtup_fsw", False)):
        wing = load_wing(find_sample(name))
        Q = Stages().forces(wing)
        assert (Q._groups is not None) == grouped, name
        per_strip = dataclasses.replace(Q)                    # a fresh one: force the other path
        object.__setattr__(per_strip, "_groups", None)
        k = np.geomspace(3.0, 1e-3, 40)
        assert np.allclose(Q(k), per_strip(k), rtol=1e-12, atol=1e-14 * np.abs(Q(k)).max())
        assert np.allclose(Q.steady(), per_strip.steady(), rtol=1e-12,
                           atol=1e-14 * np.abs(Q.steady()).max())
        assert isinstance(Q, ModalStrips)


def test_a_planform_keeps_its_strips_and_their_steady_matrix():
    """Layups on one planform share the strips (and A0 on one DOF map) the process keeps; a
    changed planform, aerodynamic table or Mach number gets its own, and the kept A0 equals
    one formed afresh."""
    from dataclasses import replace

    from solver.aero import strip
    from solver.analysis import Stages
    from solver.io.wingfile import load_wing
    from solver.studies.variations import rotate_plies, with_sweep
    from wingviz.samples import find_sample

    wing = load_wing(find_sample("builtup_fsw"))
    turned = rotate_plies(wing, 0.3)
    a, b = (strip.MODEL.geometry(w) for w in (wing, turned))
    assert a is b
    for other in (with_sweep(wing, -0.2), replace(wing, aero=replace(wing.aero, lift_slope=5.5)),
                  replace(wing, flow=replace(wing.flow, mach=0.3))):
        assert strip.MODEL.geometry(other) is not a
    ops = [Stages().operator(w) for w in (wing, turned)]
    assert ops[0].model.dofs is ops[1].model.dofs
    assert ops[0].steady() is ops[1].steady()
    fresh = ops[1]._assembled(ops[1].strips.steady_coefficients(), 2.0)
    assert abs(ops[1].steady() - fresh).max() == 0.0
