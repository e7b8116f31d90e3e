"""The issue-11 reproducers of sections B7, C8-C11 and D13, as a user runs them: hostile
names never reach the terminal raw, every bad input is one clean line and exit 2, absurd
magnitudes are refused by the model's own rules with the right key, memory is bounded."""
from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from solver import BeamSection, Flow, Material, ModelError, parse_wing
from solver.resources import analysis_bytes, available_bytes
from wingviz.editor.document import WingDoc, rotate
from wingviz.samples import find_sample
from wingviz.text import markdown_text, plain

GOLAND = find_sample("goland").read_text(encoding="utf-8")
BOX = find_sample("box_beam_ud").read_text(encoding="utf-8")
ESC_NAME = "\u001b]0;pwned\u0007\u001b[2J"
RAW = re.compile("[\x00-\x08\x0b-\x1f\x7f\u202a-\u202e\u2066-\u2069]")


def run(*args, env=None):
    return subprocess.run([sys.executable, "-m", "wingviz", *args], capture_output=True,
                          text=True, timeout=300, env=env)


def wing_file(tmp_path, text, name="wing.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def one_clean_error(r) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr[-1000:])
    assert "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr[:500]
    assert not RAW.search(r.stderr)
    return lines[0]


# ----------------------------------------------------------------------------- B7, C9

@pytest.mark.parametrize("name", [ESC_NAME, "[/]", "[bold]x[/bold] \u202eevil", "[link=x]y"])
@pytest.mark.parametrize("command", ["check", "analyze"])
def test_hostile_names_are_printed_as_text(tmp_path, name, command):
    text = GOLAND.replace('name = "Goland wing"', f"name = {json.dumps(name)}")
    r = run(command, wing_file(tmp_path, text))
    assert r.returncode == 0, r.stderr
    assert "Traceback" not in r.stderr and not RAW.search(r.stdout + r.stderr)
    assert plain(name) in r.stdout            # shown, escaped, brackets as typed


def test_hostile_name_in_a_sweep_and_an_edit(tmp_path):
    text = BOX.replace('name = "Unidirectional box beam"', f"name = {json.dumps('[/]' + ESC_NAME)}")
    path = wing_file(tmp_path, text)
    r = run("sweep", path, "--rotate-plies", "0:10:10")
    assert r.returncode == 0, r.stderr
    assert "[/]\\x1b]0;pwned" in r.stdout and not RAW.search(r.stdout + r.stderr)
    r = run("rotate", path, "--by", "5")
    assert r.returncode == 0, r.stderr
    assert not RAW.search(r.stdout + r.stderr)


def test_a_huge_echoed_value_is_cut(tmp_path):
    text = GOLAND.replace('finite_span = "none"', f'finite_span = "{"x" * 1_000_000}"')
    line = one_clean_error(run("check", wing_file(tmp_path, text)))
    assert len(line) < 400 and "(1000002 characters)" in line


def test_a_hostile_file_name_is_printed_as_text(tmp_path):
    path = wing_file(tmp_path, "name = 1\n", name="\u001b[31mred.toml")
    line = one_clean_error(run("check", path))
    assert "\\x1b[31mred.toml" in line


def test_escapes_for_the_browser_keep_the_text():
    assert markdown_text("a*b*_c_ [x](y) <b>&") == \
        "a\\*b\\*\\_c\\_ \\[x\\]\\(y\\) &lt;b&gt;&amp;"


# ----------------------------------------------------------------------------- C8, C11

@pytest.mark.parametrize("nested", ["a = " + "[" * 500 + "]" * 500,
                                    "a = " + "{a = " * 330 + "1" + "}" * 330])
def test_deep_nesting_is_one_clean_line(tmp_path, nested):
    line = one_clean_error(run("check", wing_file(tmp_path, GOLAND + "\n" + nested + "\n")))
    assert "nested too deeply" in line


def test_a_byte_order_mark_is_accepted_and_kept(tmp_path):
    path = wing_file(tmp_path, "\ufeff" + BOX)
    r = run("check", path)
    assert r.returncode == 0, r.stderr
    assert parse_wing("\ufeff" + GOLAND).name == "Goland wing"
    doc = WingDoc.load(path)
    doc.apply(rotate, [1], 5.0)
    assert doc.text.startswith("\ufeff") and "angle = 5.0" in doc.text


def test_underflowing_stiffnesses_blame_the_key_the_file_sets(tmp_path):
    text = GOLAND.replace("EI = 9.77e6", "EI = 1e-200").replace("GJ = 0.987e6", "GJ = 1e-200")
    line = one_clean_error(run("check", wing_file(tmp_path, text)))
    assert "segments[0].section.EI:" in line and ".K:" not in line
    with pytest.raises(ModelError) as err:       # the Python API: the same rule
        BeamSection(EI=1e-200, GJ=1e-200, mass=1.0, inertia=1.0, elastic_axis=0.3,
                    mass_axis=0.4)
    assert err.value.key == "EI"


# ----------------------------------------------------------------------------- C10

@pytest.mark.parametrize("old, new, key", [
    ("density = 1.225", "density = 1e308", "flow.density"),
    ("EI = 9.77e6", "EI = 1e300", "segments[0].section.EI"),
    ("mass = 35.71", "mass = 1e-300", "segments[0].section.mass"),
    ("lift_slope = 6.2832", "lift_slope = 1e300", "aero.lift_slope"),
    ('method = "vg"', 'method = "vg"\nmax_speed = 1e300', "analysis.max_speed"),
    ("chord = 1.8288", "chord = 1e308", "segments[0].chord"),
])
def test_absurd_magnitudes_are_refused_with_the_range(tmp_path, old, new, key):
    path = wing_file(tmp_path, GOLAND.replace(old, new))
    for command in ("check", "analyze"):
        line = one_clean_error(run(command, path))
        assert f"{key}: must be" in line and "the range of" in line


def test_absurd_ply_moduli_are_refused(tmp_path):
    text = BOX.replace("E1 = 131.0e9", "E1 = 1e-300")
    line = one_clean_error(run("check", wing_file(tmp_path, text)))
    assert "materials.graphite_epoxy.E1: must be from 1 to 1e+13 Pa" in line
    with pytest.raises(ModelError) as err:
        Material.from_isotropic("m", E=1e-300, nu=0.3, density=1000.0)
    assert err.value.key == "E"
    with pytest.raises(ModelError):
        Flow(density=1e308)


# ----------------------------------------------------------------------------- D13

def test_modes_are_capped(tmp_path):
    text = GOLAND.replace("modes = 8", "modes = 500").replace("elements = 10", "elements = 300")
    line = one_clean_error(run("analyze", wing_file(tmp_path, text)))
    assert "analysis.modes: must be <= 50" in line


def test_memory_is_checked_against_the_process_limit(tmp_path):
    """Under ``ulimit -v`` a large analysis is refused before it allocates."""
    text = GOLAND.replace("modes = 8", "modes = 50").replace("elements = 10", "elements = 1000")
    path = wing_file(tmp_path, text)
    need = analysis_bytes(1000, 50)
    script = ("import resource, sys, runpy;"
              "from solver.resources import _virtual_size;"
              f"limit = _virtual_size() + {need // 2};"
              "resource.setrlimit(resource.RLIMIT_AS, (limit, limit));"
              f"sys.argv = ['wingviz', 'analyze', {path!r}];"
              "runpy.run_module('wingviz', run_name='__main__')")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                       timeout=120)
    line = one_clean_error(r)
    assert "need about" in line and "ulimit -v" in line
    assert available_bytes() is None or available_bytes() > 0


def test_mathtext_in_a_name_is_plotted_as_text(tmp_path):
    """A relative of C9: matplotlib would read ``$...$`` in a title as mathtext and abort."""
    name = "a$\\frac{$b [/]"
    path = wing_file(tmp_path, GOLAND.replace('name = "Goland wing"', f"name = {json.dumps(name)}"))
    r = run("analyze", path, "--plot", str(tmp_path / "vg.png"))
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-1500:]
    box = BOX.replace('name = "Unidirectional box beam"', f"name = {json.dumps(name)}")
    r = run("sweep", wing_file(tmp_path, box, "box.toml"), "--rotate-plies", "0:10:10",
            "--plot", str(tmp_path / "sweep.png"))
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-1500:]
    assert (tmp_path / "vg.png").stat().st_size > 10_000 and (tmp_path / "sweep.png").exists()


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_matrices_are_checked_finite_before_solving():
    """Past the rules (a value set behind the model's back), the solver still refuses to
    solve non-finite matrices, with a ModelError rather than a LAPACK error (numpy's
    warnings of the overflow that makes them so are expected)."""
    from solver import analyze

    wing = parse_wing(GOLAND)
    object.__setattr__(wing.segments[0].section, "EI", 1e308)
    with pytest.raises(ModelError, match="the stiffness matrix is not finite"):
        analyze(wing)
