"""Where a study runs, from the options (issue 15): one place at a time, counts at least 1,
``--workers``/``--dask-local`` over ``$WINGVIZ_SCHEDULER``; shared by sweep and optimize."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from wingviz.cli.common import SCHEDULER_ENV

pytestmark = pytest.mark.xdist_group("dask-clusters")   # see docs/testing.md


def _wingviz(*args, env=None):
    return subprocess.run([sys.executable, "-m", "wingviz", *args], capture_output=True, text=True,
                          timeout=120, env={**os.environ, **(env or {})})


@pytest.mark.parametrize("args, message", [
    (["--workers", "2", "--dask-local", "2"], "error: --workers and --dask-local exclude each other"),
    (["--scheduler", "tcp://127.0.0.1:1", "--dask-local", "2"],
     "error: --scheduler and --dask-local exclude each other"),
    (["--dask-local", "0"], "error: --dask-local: must be at least 1, not 0"),
    (["--workers", "0"], "error: --workers: must be at least 1, not 0"),
])
def test_bad_backend_options_are_refused(args, message):
    for command in (["sweep", "goland", "--sweep-angle", "0:10:10"],
                    ["optimize", "goland", "--vary", "rotation", "--out", "never.toml"]):
        run = _wingviz(*command, *args)
        assert run.returncode == 2 and run.stdout == "", run.stderr
        assert run.stderr.startswith(message) and len(run.stderr.splitlines()) == 1
    assert not os.path.exists("never.toml")


def test_local_workers_given_win_over_the_scheduler_of_the_environment():
    run = _wingviz("sweep", "goland", "--sweep-angle", "0:10:10", "--workers", "1", "--json",
                   env={SCHEDULER_ENV: "tcp://127.0.0.1:1"})
    assert run.returncode == 0, run.stderr
    assert "Dask" not in run.stderr


def test_without_the_dask_extra_the_cluster_options_say_how_to_install_it(tmp_path):
    blocked = tmp_path / "distributed"
    blocked.mkdir()
    (blocked / "__init__.py").write_text("raise ImportError(\"No module named 'distributed'\")\n")
    path = os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])
    run = _wingviz("sweep", "goland", "--sweep-angle", "0:10:10", "--dask-local", "2",
                   env={"PYTHONPATH": path})
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.strip() == ("error: --dask-local needs Dask (No module named 'distributed'): "
                                  'pip install "wingviz[dask]"')
