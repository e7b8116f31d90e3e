"""`wingviz serve` and `wingviz screenshot` as a user runs them (subprocesses)."""
from __future__ import annotations

import re
import signal
import subprocess
import sys
import urllib.request

import matplotlib.image
import numpy as np

from wingviz.viewer.geometry import COLORS

from .conftest import SAMPLES, mask


def _run(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "wingviz", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_serve_prints_a_loopback_url_and_stops_on_ctrl_c():
    proc = subprocess.Popen([sys.executable, "-m", "wingviz", "serve", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert "builtup_fsw.toml" in line                 # the bundled default wing
        url = re.search(r"http://\S+", line).group(0)
        assert url.startswith("http://127.0.0.1:")
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"<html" in page.read(2000).lower()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)   # an upper bound: a loaded machine is slow
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0
    assert "Traceback" not in err


def test_serve_stops_cleanly_on_a_ctrl_c_the_moment_its_url_is_printed():
    """A user may press Ctrl-C as soon as the line appears: before, one sent then reached the
    command before it was listening for it, and it ended with exit 130 (14 of 20 tries)."""
    for _ in range(3):
        proc = subprocess.Popen([sys.executable, "-m", "wingviz", "serve", "--port", "0"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert "http://127.0.0.1:" in proc.stdout.readline()
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert proc.returncode == 0 and "wingviz: stopping" in err
        assert "Traceback" not in err


def test_serve_refuses_a_bad_file_with_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[segments]]\nlength = -1.0\nelements = 2\nchord = 1.0\n'
                   '[segments.section]\nkind = "beam"\nEI = 1e6\nGJ = 1e5\nmass = 10.0\n'
                   'inertia = 1.0\nelastic_axis = 0.4\nmass_axis = 0.45\n')
    result = _run("serve", str(bad), "--port", "0")
    assert result.returncode == 2
    assert "segments[0].length" in result.stderr and "Traceback" not in result.stderr


def test_screenshot_writes_the_scene(tmp_path):
    out = tmp_path / "cut.png"
    result = _run("screenshot", str(SAMPLES / "builtup_fsw.toml"), "--out", str(out),
                  "--cutaway", "--view", "iso")
    assert result.returncode == 0, result.stderr
    img = (matplotlib.image.imread(out)[..., :3] * 255).astype(np.uint8)
    assert img.shape == (1000, 1600, 3)
    assert mask(img, COLORS["web"]).sum() > 5000          # the cut-away shows the webs
    assert (img[60:120, -200:] > 245).all()               # background in a corner


def test_screenshot_rejects_bad_requests(tmp_path):
    wing = str(SAMPLES / "goland.toml")
    png = str(tmp_path / "x.png")
    for args, message in ((("--out", png, "--mode", "99"), "mode 99 out of range 1..8"),
                          (("--out", png, "--mode", "1", "--flutter"), "at most one of"),
                          (("--out", png, "--view", "under"), "--view: must be one of"),
                          (("--out", str(tmp_path / "x.txt")), "must name a .png file")):
        result = _run("screenshot", wing, *args)
        assert result.returncode == 2, args
        assert message in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def _png(path):
    return (matplotlib.image.imread(path)[..., :3] * 255).astype(np.uint8)


def test_screenshot_size_no_legend_no_selection_and_colour_by(tmp_path):
    plain = tmp_path / "plain.png"
    r = _run("screenshot", "builtup_fsw", "--out", str(plain), "--size", "800x500",
             "--no-legend", "--no-selection", "--mode", "1", "--amplitude", "0.2")
    assert r.returncode == 0, r.stderr
    img = _png(plain)
    assert img.shape == (500, 800, 3)                     # --size, kept for an iso view
    assert (img[-60:, :250] > 240).all()                  # no legend in the corner
    selected = tmp_path / "selected.png"
    r = _run("screenshot", "builtup_fsw", "--out", str(selected), "--size", "800x500",
             "--mode", "1", "--amplitude", "0.2")
    assert r.returncode == 0, r.stderr
    with_outline = _png(selected)
    assert not (with_outline[-60:, :250] > 240).all()     # the legend is there by default
    yellow = [mask(i, COLORS["selection"], tol=6, min_sat=0.6).sum() for i in (img, with_outline)]
    assert yellow[1] > 100 and yellow[0] < 0.2 * yellow[1]
    coloured = tmp_path / "thick.png"
    r = _run("screenshot", "builtup_fsw", "--out", str(coloured), "--colour-by", "thickness",
             "--size", "800x500")
    assert r.returncode == 0, r.stderr
    corner = _png(coloured)[-70:, :400]                   # the colour bar
    assert mask(corner, (68, 1, 84), tol=15, min_sat=0.5).sum() > 50       # viridis's low end
    assert mask(corner, (253, 231, 37), tol=10, min_sat=0.5).sum() > 50    # and its high end


def test_screenshot_paints_the_tolerance_map(tmp_path):
    out = tmp_path / "tolerance.png"
    r = _run("screenshot", "box_beam_ud", "--tolerance", "--out", str(out), "--size", "800x500")
    assert r.returncode == 0, r.stderr
    img = _png(out)
    red = mask(img, (103, 0, 31), tol=25, min_sat=0.5).sum()   # RdBu_r's high end: the root
    assert red > 200
    assert "tolerance" in r.stdout or out.exists()
    r = _run("screenshot", "goland", "--tolerance", "--out", str(tmp_path / "g.png"))
    assert r.returncode == 2 and "no laminates" in r.stderr and "Traceback" not in r.stderr
    r = _run("screenshot", "box_beam_ud", "--tolerance", "--colour-by", "EI_eq",
             "--out", str(tmp_path / "g.png"))
    assert r.returncode == 2 and "not with --colour-by EI_eq" in r.stderr


def test_serve_refuses_a_tolerance_map_of_a_beam_wing_before_it_starts():
    r = _run("serve", "goland", "--tolerance", "--port", "0")
    assert r.returncode == 2 and "no laminates" in r.stderr and "serving" not in r.stdout


def test_front_and_side_views_are_framed_tightly(tmp_path):
    for view in ("front", "side"):
        out = tmp_path / f"{view}.png"
        r = _run("screenshot", "builtup_fsw", "--out", str(out), "--view", view)
        assert r.returncode == 0, r.stderr
        img = _png(out)
        assert img.shape[1] == 1600 and img.shape[0] < 600, view      # not 1000 rows of sky
        rows = (img < 240).any(axis=(1, 2))
        assert rows.mean() > 0.6, view                                  # most rows hold the wing


def test_screenshot_options_reach_the_renderer(monkeypatch, tmp_path):
    from typer.testing import CliRunner

    import wingviz.viewer.screenshot
    from wingviz.cli import app

    seen = {}
    monkeypatch.setattr(wingviz.viewer.screenshot, "screenshot",
                        lambda wing, out, **kw: seen.update(kw) or out)
    r = CliRunner().invoke(app, ["screenshot", "goland", "--out", str(tmp_path / "x.png"),
                                 "--amplitude", "0.25", "--size", "640x480", "--no-legend",
                                 "--no-selection", "--no-aids", "--colour-by", "GJ_eq"])
    assert r.exit_code == 0, r.stderr
    assert seen["amplitude"] == 0.25 and seen["size"] == (640, 480)
    assert not seen["legend"] and not seen["selection"] and not seen["aids"]
    assert seen["colour_by"] == "GJ_eq"


def test_screenshot_refuses_what_the_wing_cannot_show(tmp_path):
    png = str(tmp_path / "x.png")
    for args, message in (
            (("goland", "--cutaway"), "--cutaway: Goland wing has no box top cover to hide"),
            (("goland", "--colour-by", "thickness"), "Goland wing has no laminates"),
            (("goland", "--colour-by", "colour"), "--colour-by: must be one of laminate"),
            (("goland", "--size", "big"), "--size: expected WIDTHxHEIGHT"),
            (("goland", "--size", "10x10"), "must be 64..8192 pixels"),
            (("goland", "--amplitude", "2"), "--amplitude: must be 0..1")):
        r = _run("screenshot", *args, "--out", png)
        assert r.returncode == 2, args
        assert message in r.stderr and "Traceback" not in r.stderr, (args, r.stderr)
    assert not (tmp_path / "x.png").exists()


def test_serve_reports_a_busy_port():
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.Popen([sys.executable, "-m", "wingviz", "serve", "goland", "--port",
                                 str(port)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        try:
            line = proc.stdout.readline()
            url = re.search(r"http://\S+", line).group(0)
            assert not url.endswith(f":{port}")
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=60)   # an upper bound: a loaded machine is slow
        finally:
            if proc.poll() is None:
                proc.kill()
    assert f"port {port} is in use" in err and "pass --port to choose one" in err
