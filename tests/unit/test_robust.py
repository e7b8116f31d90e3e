"""The Monte Carlo of ply misalignment (solver.studies.robust): exact with no scatter,
reproducible for a seed whatever the workers, its statistics, its mean converging as 1/√N."""
import math

import numpy as np
import pytest

from solver import AnalysisOptions, Material, PlateSection, Ply, Segment, Wing, load_wing
from solver.io.results import robust_json
from solver.rules import ModelError
from solver.studies.executor import LocalProcesses
from solver.studies.robust import Distribution, PlyScatter, ply_count, robustness
from solver.studies.study import StudyPoint
from wingviz.samples import find_sample

PLATE = Material.orthotropic("plate", E1=6.9e10, E2=5.0e9, G12=1.5e10, nu12=0.30, density=2710.0)


def _plate(elements: int = 4) -> Wing:
    """A cheap wing (≈ 10 ms an analysis) whose flutter speed is in range for every sample."""
    lam = tuple(Ply(PLATE, math.radians(a), 0.0049 / 4) for a in (45, -45, -45, 45))
    return Wing("plate", (Segment(1.5, 0.0, elements, 0.1, 0.1, PlateSection(lam)),),
                analysis=AnalysisOptions(modes=4))


@pytest.fixture(scope="module")
def box():
    return load_wing(find_sample("box_beam_ud"))


def test_no_scatter_is_the_deterministic_answer_exactly(box):
    r = robustness(box, PlyScatter(0.0, 0.0, seed=3), 3)
    for p in r.points:
        assert p.divergence_speed_m_s == r.nominal.divergence_speed_m_s
        assert p.flutter_speed_m_s == r.nominal.flutter_speed_m_s
    assert PlyScatter(0.0).wing_at(box, 5.0) == box
    assert r.divergence.std == 0.0 and r.flutter.standard_error == 0.0


def test_every_ply_of_every_laminate_gets_its_own_draw(box):
    n = ply_count(box)
    assert n == 2 * 10 + 2                            # covers and the two one-ply webs
    w = PlyScatter(math.radians(2), 0.05, seed=1).wing_at(box, 7.0)
    angles, factors = PlyScatter(math.radians(2), 0.05, seed=1).draws(7, n)
    sec, old = w.segments[0].section, box.segments[0].section
    got = [p.angle - q.angle for p, q in zip(sec.top + sec.bottom, old.top + old.bottom)]
    assert got == pytest.approx(list(angles[:20]), abs=1e-15)
    assert sec.top[0].thickness == pytest.approx(old.top[0].thickness * factors[0], rel=1e-15)
    assert sec.webs[0].laminate[0].angle - old.webs[0].laminate[0].angle == pytest.approx(angles[20])
    assert len(set(np.round(angles, 12))) == n        # independent: no two the same


def test_the_draws_depend_on_the_seed_and_the_sample_alone():
    s = PlyScatter(math.radians(2), seed=11)
    a = s.draws(4, 10)[0]
    assert np.array_equal(a, s.draws(4, 10)[0])       # any process, any order
    child = np.random.SeedSequence(11).spawn(5)[4]    # the 4th child of the seed
    assert np.array_equal(a, math.radians(2) * np.random.default_rng(child).standard_normal(10))
    assert not np.array_equal(a, s.draws(5, 10)[0])
    assert not np.array_equal(a, PlyScatter(math.radians(2), seed=12).draws(4, 10)[0])
    # thickness scatter on: the angle draws stay as they were
    assert np.array_equal(a, PlyScatter(math.radians(2), 0.1, seed=11).draws(4, 10)[0])


def test_the_same_samples_on_one_or_two_workers():
    w = _plate()
    s = PlyScatter(math.radians(2), 0.03, seed=5)
    one = robustness(w, s, 24)
    two = robustness(w, s, 24, executor=LocalProcesses(2))
    assert [p.flutter_speed_m_s for p in one.points] == [p.flutter_speed_m_s for p in two.points]
    assert robust_json(one) == robust_json(two)


def test_bad_scatter_is_refused(box):
    for kwargs in ({"angle_sigma": -0.1}, {"angle_sigma": math.nan},
                   {"angle_sigma": 0.1, "thickness_sigma": 0.6}, {"angle_sigma": 0.1, "seed": -1}):
        with pytest.raises(ModelError):
            PlyScatter(**kwargs)
    with pytest.raises(ModelError, match="samples"):
        robustness(box, PlyScatter(0.1), 0)
    with pytest.raises(ModelError, match="does not exist"):
        PlyScatter(0.1).wing_at(box, 1.5)


def _points(vd):
    return [StudyPoint(0.0, v, None, None, None, ()) for v in vd]


def test_the_distribution_statistics():
    d = Distribution(np.array([200.0, 210.0, 220.0, 230.0, math.inf]))
    assert d.beyond_range == 1 and d.mean is None and d.std is None
    assert d.quantile(0.5) == 220.0 and d.quantile(0.95) is None      # beyond the range
    assert d.quantile(0.0) == 200.0 and d.below(215.0) == 0.4 and d.below(1e9) == 0.8
    d = Distribution(np.array([1.0, 2.0, 3.0, 4.0]))
    assert d.mean == 2.5 and d.std == pytest.approx(np.std([1, 2, 3, 4], ddof=1))
    assert d.standard_error == pytest.approx(d.std / 2)
    one = Distribution(np.array([250.0]))
    assert one.mean == 250.0 and one.std is None and one.standard_error is None


def test_the_sample_mean_converges_as_one_over_root_n():
    """1024 samples of the cheap plate's flutter speed, cut into batches of n = 4, 16, 64:
    the spread of the batch means about the grand mean times √n must be the same for every
    n (the sample standard deviation σ), i.e. the error of a mean of n samples is σ/√n.

    Tolerance: the RMS of k batch means estimates σ/√n with a relative standard error of
    1/√(2(k - 1)) (chi distribution with k - 1 degrees of freedom): 0.044, 0.089, 0.18 for
    k = 256, 64, 16; three of those bound each ratio. The fitted slope of log RMS against
    log n is -0.5 within three standard errors of the fit propagated from those errors."""
    r = robustness(_plate(), PlyScatter(math.radians(2), seed=2026), 1024,
                   executor=LocalProcesses(2))
    v = r.flutter.speeds
    assert np.isfinite(v).all()
    sigma = v.std(ddof=1)
    sizes = np.array([4, 16, 64])
    rms = []
    for n in sizes:
        means = v.reshape(-1, n).mean(axis=1)
        k = len(means)
        rms.append(np.sqrt(np.sum((means - v.mean()) ** 2) / (k - 1)))
        assert math.sqrt(n) * rms[-1] / sigma == pytest.approx(1.0, abs=3 / math.sqrt(2 * (k - 1)))
    rel = np.array([1 / math.sqrt(2 * (len(v) // n - 1)) for n in sizes])
    x = np.log(sizes)
    slope, _ = np.polyfit(x, np.log(rms), 1, w=1 / rel)
    # the standard error of a weighted least-squares slope with known errors rel
    w = 1 / rel**2
    slope_se = math.sqrt(1 / (np.sum(w * x**2) - np.sum(w * x) ** 2 / np.sum(w)))
    assert slope == pytest.approx(-0.5, abs=3 * slope_se)
    # and the reported standard error of the whole run is σ/√N
    assert r.flutter.standard_error == pytest.approx(sigma / 32, rel=1e-12)
