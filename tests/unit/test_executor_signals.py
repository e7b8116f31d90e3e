"""The executors' signal handling (issues 11 and 15): a Ctrl-C or SIGTERM while workers start
is held, wherever it lands, and acted on as the start ends (:func:`stops_held`); the fork
server is started so that it and what it forks never act on SIGINT, and a Ctrl-C the moment
it is born is not lost. (It was, when the Dask cluster's forkserver started with SIGINT
ignored: the sweep ran to its end, and the CLI test of a Ctrl-C during the start timed out
on its full output pipe. Without the block, a Ctrl-C while the local pool's fork server
imported printed its traceback.)"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from solver.studies.executor import _STOPS, Terminated, stopping_on_sigterm, stops_held


def _from_another_thread(signum: int) -> None:
    """``signum`` sent to this process by another thread, while the main thread waits on a
    lock (as Dask's start-up does), and the wait goes on to its end."""
    sender = threading.Thread(target=lambda: (time.sleep(0.05), os.kill(os.getpid(), signum)))
    sender.start()
    threading.Event().wait(0.3)
    sender.join()


def test_a_ctrl_c_within_the_block_is_held_then_raised_as_it_ends():
    before = signal.getsignal(signal.SIGINT)
    reached_the_end = False
    with pytest.raises(KeyboardInterrupt):
        with stops_held():
            _from_another_thread(signal.SIGINT)
            reached_the_end = True
    assert reached_the_end
    assert signal.getsignal(signal.SIGINT) is before


def test_a_sigterm_within_the_block_raises_terminated_as_it_ends():
    with stopping_on_sigterm():
        handler = signal.getsignal(signal.SIGTERM)
        with pytest.raises(Terminated):
            with stops_held():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)
        assert signal.getsignal(signal.SIGTERM) is handler


def test_the_first_stop_noted_is_the_one_acted_on():
    with stopping_on_sigterm(), pytest.raises(Terminated):
        with stops_held():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)


def test_without_a_stop_the_block_ends_normally_and_the_handlers_are_back():
    before = {s: signal.getsignal(s) for s in _STOPS}
    with stops_held():
        time.sleep(0.01)
    assert {s: signal.getsignal(s) for s in _STOPS} == before


def test_outside_the_main_thread_it_changes_nothing():
    seen = []

    def run():
        with stops_held():
            seen.append(signal.getsignal(signal.SIGINT))

    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert seen == [signal.getsignal(signal.SIGINT)]


def _run(tmp_path, script: str) -> list[str]:
    """``script`` in a fresh interpreter (its own fork server): its stdout's words."""
    path = tmp_path / "script.py"
    path.write_text(script)
    return subprocess.run([sys.executable, str(path)], capture_output=True, text=True,
                          timeout=120, check=True).stdout.split()


FORKED_CHILD = """
import signal
from solver.studies.executor import _context, start_fork_server_deaf_to_ctrl_c

def sigint_state(queue):
    fields = dict(line.split(":", 1) for line in open("/proc/self/status") if ":" in line)
    bit = 1 << (signal.SIGINT - 1)
    queue.put((bool(int(fields["SigBlk"], 16) & bit), bool(int(fields["SigIgn"], 16) & bit)))

if __name__ == "__main__":
    ctx = _context()
    start_fork_server_deaf_to_ctrl_c()
    queue = ctx.Queue()
    child = ctx.Process(target=sigint_state, args=(queue,))
    child.start()
    print(*queue.get(timeout=60))
    child.join(timeout=60)
    print(signal.getsignal(signal.SIGINT) is signal.default_int_handler,
          signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))
"""


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")
def test_a_process_the_fork_server_forks_never_acts_on_sigint_and_this_one_still_does(tmp_path):
    """Before any of its own code runs, a forked worker has SIGINT blocked (a Ctrl-C at the
    terminal cannot stop it half started); the study's process has its handler back and
    SIGINT unblocked."""
    blocked, ignored, handler_back, still_blocked = (
        word == "True" for word in _run(tmp_path, FORKED_CHILD))
    assert blocked or ignored
    assert handler_back and not still_blocked


CTRL_C_AS_THE_FORK_SERVER_IS_BORN = """
import os, signal
from multiprocessing import util
from solver.studies.executor import _context, start_fork_server_deaf_to_ctrl_c, stops_held

spawn = util.spawnv_passfds

def spawn_then_ctrl_c(path, args, passfds):
    pid = spawn(path, args, passfds)
    if any("multiprocessing.forkserver" in os.fsdecode(a) for a in args):
        os.kill(os.getpid(), signal.SIGINT)
    return pid

util.spawnv_passfds = spawn_then_ctrl_c
_context()
try:
    with stops_held():
        start_fork_server_deaf_to_ctrl_c()
        print("held")
except KeyboardInterrupt:
    print("acted on")
"""


def test_a_ctrl_c_the_moment_the_fork_server_is_born_is_held_not_lost(tmp_path):
    assert _run(tmp_path, CTRL_C_AS_THE_FORK_SERVER_IS_BORN) == ["held", "acted", "on"]
