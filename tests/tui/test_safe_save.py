"""Atomic saves: backup kept, permissions kept, and a SIGKILL mid-save never leaves a torn file."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import pytest

import wingviz.editor.safe_save as safe_save
from wingviz.editor.safe_save import atomic_save, backup_path


def test_save_replaces_the_file_and_keeps_the_previous_version(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text("old = 1\n")
    os.chmod(path, 0o640)
    atomic_save(path, "new = 2\n")
    assert path.read_text() == "new = 2\n"
    assert backup_path(path).read_text() == "old = 1\n"
    assert (path.stat().st_mode & 0o777) == 0o640
    atomic_save(path, "newer = 3\n")
    assert backup_path(path).read_text() == "new = 2\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wing.toml", "wing.toml.bak"]


def test_a_backup_already_linked_to_the_file_leaves_no_temporary(tmp_path):
    """A save killed between its backup and its rename leaves NAME.bak a hard link of NAME."""
    path = tmp_path / "wing.toml"
    path.write_text("current\n")
    os.link(path, backup_path(path))
    atomic_save(path, "next\n")
    assert backup_path(path).read_text() == "current\n" and path.read_text() == "next\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wing.toml", "wing.toml.bak"]


def test_save_through_a_symlink_replaces_the_target(tmp_path):
    real = tmp_path / "real.toml"
    real.write_text("a\n")
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    atomic_save(link, "b\n")
    assert link.is_symlink() and real.read_text() == "b\n"
    assert (tmp_path / "real.toml.bak").read_text() == "a\n"


def test_a_new_file_gets_the_umask_mode_and_no_backup(tmp_path):
    old_mask = os.umask(0o027)
    try:
        written = atomic_save(tmp_path / "new.toml", "a = 1\n")
    finally:
        os.umask(old_mask)
    assert written == tmp_path / "new.toml" and written.read_text() == "a = 1\n"
    assert (written.stat().st_mode & 0o777) == 0o640
    assert [p.name for p in tmp_path.iterdir()] == ["new.toml"]


def test_save_through_a_dangling_symlink_creates_the_target(tmp_path):
    link = tmp_path / "link.toml"
    link.symlink_to(tmp_path / "real.toml")
    atomic_save(link, "b\n")
    assert link.is_symlink() and (tmp_path / "real.toml").read_text() == "b\n"


def test_a_failed_write_leaves_the_file_and_no_temporary(tmp_path, monkeypatch):
    path = tmp_path / "wing.toml"
    path.write_text("old\n")

    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(safe_save.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space"):
        atomic_save(path, "new\n")
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["wing.toml"]


SAVER = r"""
import importlib.util, sys
spec = importlib.util.spec_from_file_location("safe_save", sys.argv[1])
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
texts = [open(sys.argv[3]).read(), open(sys.argv[4]).read()]
print("ready", flush=True)
i = 1
while True:
    mod.atomic_save(sys.argv[2], texts[i % 2])
    i += 1
"""


def test_sigkill_during_saves_leaves_the_old_or_the_new_file_whole(tmp_path):
    """A process saving in a loop is killed at random moments, 40 times; every time the wing
    file (and its backup) holds one of the two versions exactly."""
    line_a = "# version A " + "a" * 60 + "\n"
    line_b = "# version B " + "b" * 70 + "\n"
    texts = [line_a * 12000, line_b * 9000]  # about 0.9 MB and 0.7 MB
    sources = [tmp_path / "a.txt", tmp_path / "b.txt"]
    for src, text in zip(sources, texts):
        src.write_text(text)
    path = tmp_path / "work" / "wing.toml"
    path.parent.mkdir()
    path.write_text(texts[0])
    rng = random.Random(5)
    saves_seen = set()
    for _ in range(40):
        proc = subprocess.Popen([sys.executable, "-c", SAVER, safe_save.__file__, str(path),
                                 *map(str, sources)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline() == "ready\n"
        time.sleep(rng.uniform(0.0, 0.06))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        proc.stdout.close()
        assert proc.returncode == -signal.SIGKILL
        current = path.read_text()
        assert current in texts, "torn wing file"
        saves_seen.add(current[:12])
        bak = backup_path(path)
        if bak.exists():
            assert bak.read_text() in texts, "torn backup"
    assert saves_seen == {"# version A ", "# version B "}  # kills landed at different points
    leftovers = [p for p in path.parent.iterdir() if p.name.endswith(".tmp")]
    assert leftovers, "no kill landed in the middle of a save"
    old = time.time() - 2 * safe_save.STALE_AFTER
    for p in leftovers:
        os.utime(p, (old, old))
    atomic_save(path, texts[0])
    assert sorted(p.name for p in path.parent.iterdir()) == ["wing.toml", "wing.toml.bak"]


# ----------------------------------------------------------------------------- issue 11, D15

def test_a_read_only_file_is_refused_unless_forced(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text("old\n")
    os.chmod(path, 0o444)
    with pytest.raises(safe_save.SaveRefused) as err:     # root too: the mode bits decide
        atomic_save(path, "new\n")
    assert "read-only (mode 0444)" in err.value.strerror and "--force" in err.value.strerror
    assert path.read_text() == "old\n" and not backup_path(path).exists()
    atomic_save(path, "new\n", force=True)
    assert path.read_text() == "new\n" and (path.stat().st_mode & 0o777) == 0o444
    assert backup_path(path).read_text() == "old\n"


@pytest.mark.skipif(os.geteuid() != 0, reason="giving a file to another owner needs root")
def test_the_owner_and_group_are_kept(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text("old\n")
    os.chown(path, 1234, 5678)
    atomic_save(path, "new\n")
    st = path.stat()
    assert (st.st_uid, st.st_gid) == (1234, 5678)
    assert (backup_path(path).stat().st_uid, backup_path(path).stat().st_gid) == (1234, 5678)


def test_an_owner_change_is_refused_unless_forced(tmp_path, monkeypatch):
    """A user who may not chown (not root) would take the file over: refused."""
    path = tmp_path / "wing.toml"
    path.write_text("old\n")

    def not_allowed(*args):
        raise PermissionError(1, "Operation not permitted")
    real_stat = os.stat
    monkeypatch.setattr(safe_save.os, "chown", not_allowed)
    monkeypatch.setattr(safe_save.os, "stat", lambda p, *a, **k: _owned_by(real_stat(p, *a, **k), p, path))
    with pytest.raises(safe_save.SaveRefused) as err:
        atomic_save(path, "new\n")
    assert "belongs to user 4321" in err.value.strerror and path.read_text() == "old\n"


def _owned_by(st, p, path):
    """``st`` as if ``path`` belonged to uid 4321 (the temporary files stay ours)."""
    if os.fspath(p) != os.fspath(path):
        return st
    values = list(st)
    values[4] = 4321
    return os.stat_result(values)


def test_a_symlinked_file_names_the_backup_next_to_its_target(tmp_path):
    from typer.testing import CliRunner

    from wingviz.cli import app
    from wingviz.samples import find_sample

    real = tmp_path / "real.toml"
    real.write_text(find_sample("box_beam_ud").read_text())
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    # wide enough that the path (long under a test runner's worker folders) is not wrapped
    res = CliRunner().invoke(app, ["rotate", str(link), "--by", "5"], env={"COLUMNS": "1000"})
    assert res.exit_code == 0, res.output
    assert f"(previous version: {tmp_path / 'real.toml.bak'})" in " ".join(res.stdout.split())
    assert (tmp_path / "real.toml.bak").exists() and not (tmp_path / "link.toml.bak").exists()


def test_the_backup_is_never_a_hard_link_of_the_file(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text("one\n")
    atomic_save(path, "two\n")
    assert os.stat(path).st_ino != os.stat(backup_path(path)).st_ino
    assert os.stat(backup_path(path)).st_nlink == 1
    # a backup left hard-linked by an older save is replaced by a copy
    os.unlink(backup_path(path))
    os.link(path, backup_path(path))
    real_replace = os.replace

    def failing_replace(src, dst):
        if os.fspath(dst) == os.fspath(path):
            raise OSError(5, "I/O error")
        return real_replace(src, dst)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(safe_save.os, "replace", failing_replace)
        with pytest.raises(OSError):
            atomic_save(path, "three\n")
    assert path.read_text() == "two\n"
    assert os.stat(backup_path(path)).st_nlink == 1        # a copy, even after a failed save
    with path.open("a") as f:                                # an in-place change elsewhere
        f.write("appended\n")
    assert backup_path(path).read_text() == "two\n"


def test_the_cli_refuses_a_read_only_file_unless_forced(tmp_path):
    from typer.testing import CliRunner

    from wingviz.cli import app
    from wingviz.samples import find_sample

    path = tmp_path / "wing.toml"
    path.write_text(find_sample("box_beam_ud").read_text())
    os.chmod(path, 0o444)
    before = path.read_text()
    for command in (["rotate", str(path), "--by", "5"],
                    ["damage", str(path), "-e", "1", "-p", "1", "-f", "0.5"]):
        res = CliRunner().invoke(app, command)
        assert res.exit_code == 2 and "read-only (mode 0444)" in res.stderr
        assert path.read_text() == before
    res = CliRunner().invoke(app, ["rotate", str(path), "--by", "5", "--force"])
    assert res.exit_code == 0 and path.read_text() != before
