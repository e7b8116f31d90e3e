"""Issue 11, item 3: numerically meaningless crossings of g = g_s (damping of order 1e-9,
aerodynamics invisible, k at the p-k floor) are not flutter; V-g and p-k agree on them."""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from solver import analysis_json
from solver.analysis import analyze
from solver.io.wingfile import WingFileError, load_wing, parse_wing
from solver.rules import idealised
from solver.stability import flutter as fl
from wingviz.samples import find_sample

ROOT = Path(__file__).resolve().parents[2]


def _sample_text(name: str, pattern: str, replacement: str) -> str:
    text = find_sample(name).read_text(encoding="utf-8")
    new, n = re.subn(pattern, replacement, text, flags=re.M)
    assert n >= 1
    return new


def _both(text: str):
    w = parse_wing(text, "reproducer.toml")
    return analyze(w, method="vg"), analyze(w, method="pk")


def test_one_element_plate_flutters_where_pk_says():
    """plate_pm45_n1 with elements = 1: V-g used to report flutter at 6.25 m/s, 241 651 Hz,
    peak g 4.6e-10 (a spurious mode hovering about g = 0 at k ~ 1e4), p-k 55.7 m/s. Where
    such a mode crosses g = 0 is round-off (6.252 m/s on the 200-point grid; it moves with
    the grid and with the last bits of Q(k)), so the note is checked to name the mode, not
    the speed."""
    vg, pk = _both(_sample_text("plate_pm45_n1", r"^elements = 10", "elements = 1"))
    assert vg.flutter.speed_m_s == pytest.approx(pk.flutter.speed_m_s, rel=1e-6)
    assert vg.flutter.speed_m_s == pytest.approx(55.74, abs=0.01) and vg.flutter.mode == pk.flutter.mode == 3
    gone = vg.solution.set_aside
    assert gone and {c.branch + 1 for c in gone} <= {7, 8} and max(c.rise for c in gone) < 1e-8
    (note,) = [n for n in vg.notes_on("flutter") if "set aside" in n]
    assert re.match(r"flutter: \d+ crossings? of the neutral damping set aside as numerically "
                    r"meaningless, not flutter: mode 7 at \d+(\.\d+)? m/s", note)
    assert "below the 1e-06 the solvers resolve" in note


def test_air_density_1e_30_gives_no_flutter_by_either_method():
    """Goland at density 1e-30: V-g said flutter at 0.63 m/s, p-k raised a traceback."""
    vg, pk = _both(_sample_text("goland", r"^density = 1\.225.*$", "density = 1e-30"))
    for a in (vg, pk):
        assert a.flutter is None and a.divergence is None
        d = json.loads(json.dumps(analysis_json(a), allow_nan=False))
        assert d["flutter"] is None and "set aside as numerically meaningless" in d["flutter_note"]


def test_material_density_1e30_gives_no_flutter_and_the_same_divergence():
    """A box with material density 1e30: V-g said flutter at 2.41 m/s, 0.0 Hz (p-k 258 m/s
    with k at its 1e-10 floor); divergence does not depend on mass. A wing file is now
    refused at the key (the physical ranges); the solver, given the same wing in Python
    beyond them, still finds no flutter."""
    text = _sample_text("box_beam_ud", r"^density = (1600|2800)\.0.*$", "density = 1e30")
    with pytest.raises(WingFileError, match=r"density: must be from 1 to 100000 kg/m\^3"):
        parse_wing(text, "reproducer.toml")
    with idealised():
        vg, pk = _both(text)
    intact = analyze(load_wing(find_sample("box_beam_ud")))
    for a in (vg, pk):
        assert a.flutter is None
        assert a.divergence.speed_m_s == pytest.approx(intact.divergence.speed_m_s, rel=1e-9)
        assert a.solution.set_aside and all(c.rise < fl.G_RESOLUTION for c in a.solution.set_aside)


def _single_mode(peak):
    """One mode whose V-g damping rises to ``peak`` at k = 0.5 and falls again (above zero
    for 0.9 < k/0.5 < 1.1)."""
    def Q(k):
        k = np.atleast_1d(np.asarray(k, float))
        return (k**2 * 1j * peak * (1 - 100 * np.log(k / 0.5) ** 2))[:, None, None]
    return np.array([10.0]), Q


@pytest.mark.parametrize("peak, flutter", [(1e-9, False), (1e-7, False), (1e-4, True)])
def test_a_crossing_is_flutter_only_above_the_resolution(peak, flutter):
    omega, Q = _single_mode(peak)
    sol = fl.vg(omega, Q, 2.0, 1.0, v_max=1e4, k_grid=np.geomspace(5, 0.05, 400))
    assert [c.onset for c in sol.crossings] == [True, False]
    assert (sol.critical is not None) == flutter
    assert (len(sol.set_aside) == 1) != flutter
    if not flutter:
        assert sol.set_aside[0].set_aside.startswith("its damping rises only")


def test_the_cli_gives_no_traceback_and_no_fake_flutter(tmp_path):
    wing = tmp_path / "thin_air.toml"
    wing.write_text(_sample_text("goland", r"^density = 1\.225.*$", "density = 1e-30"), encoding="utf-8")
    for method in ("vg", "pk"):
        r = subprocess.run([sys.executable, "-m", "wingviz", "analyze", str(wing), "--method", method,
                            "--json"], capture_output=True, text=True, cwd=ROOT, timeout=300)
        assert r.returncode == 0 and "Traceback" not in r.stderr
        assert json.loads(r.stdout)["flutter"] is None
