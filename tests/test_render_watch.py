"""The watched runs that keep a deadlocked headless Chromium from hanging a render
(pact_drake.logs.render.run_watched), on real processes: busy, idle, forever."""

from __future__ import annotations

import os
import sys
import time

import pytest

from pact_drake.logs.render import RenderConfig, run_watched, session_cpu_s

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs Linux /proc")

BUSY = "import time\nt = time.perf_counter()\nwhile time.perf_counter() - t < {s}: pass\n"
# A parent that starts a child in a process group of its own (as Chromium's helpers are),
# writes the child's pid and then idles.
IDLE_WITH_CHILD = (
    "import os, subprocess, sys, time\n"
    "child = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(120)'],\n"
    "                         process_group=0)\n"
    "open(sys.argv[1], 'w').write(str(child.pid))\n"
    "time.sleep(120)\n"
)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def test_a_busy_process_that_exits_is_not_a_stall(tmp_path):
    run = run_watched([sys.executable, "-c", BUSY.format(s=3.0) + "print('done')"],
                      tmp_path / "log", timeout_s=60, stall_s=1.5, poll_s=0.2)
    assert run.outcome == "exited" and run.returncode == 0
    assert run.log_tail == ["done"] and run.wall_s >= 3.0


def test_an_idle_process_is_a_stall_and_its_whole_session_is_killed(tmp_path):
    pid_file = tmp_path / "child.pid"
    t0 = time.monotonic()
    run = run_watched([sys.executable, "-c", IDLE_WITH_CHILD, str(pid_file)],
                      tmp_path / "log", timeout_s=60, stall_s=1.5, poll_s=0.2)
    assert run.outcome == "stalled" and run.returncode is None
    assert 1.5 <= time.monotonic() - t0 < 20
    child = int(pid_file.read_text())
    deadline = time.monotonic() + 5
    while _alive(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(child), "the child in its own process group outlived the kill"


def test_a_process_busy_past_the_limit_times_out(tmp_path):
    run = run_watched([sys.executable, "-c", BUSY.format(s=120)], tmp_path / "log",
                      timeout_s=2.0, stall_s=30, poll_s=0.2)
    assert run.outcome == "timeout" and 2.0 <= run.wall_s < 15


def test_session_cpu_counts_this_process_session():
    here = session_cpu_s(os.getsid(0))
    assert here is not None and here > 0
    assert session_cpu_s(2**22 + 12345) == 0  # no such session


def test_a_render_needs_at_least_one_attempt():
    with pytest.raises(ValueError, match="attempts=0"):
        RenderConfig(attempts=0)
    assert RenderConfig().attempts == 3
