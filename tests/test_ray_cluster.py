"""A sweep on a real two-node Ray cluster (the ``cluster`` extra), as on two machines.

A head and one more node are started on the loopback address with ``ray start
--head`` and ``ray start --address`` (each ``--block`` in its own session, with a
private temp dir and auth token), torn down in a ``finally`` by their process
groups. ``pact-drake benchmark --ray-address`` runs a small sweep there: its
records equal those of the same sweep in spawn workers, field for field except the
wall-clock ones, and the episodes ran on both nodes. Then a node is killed (its
raylet and workers, found through /proc, SIGKILL) while an episode runs on it (one
that a process of the node started, its episode.log says, and past its first
checkpoint): Ray retries the task,
the episode resumes its run directory, the sweep finishes, and the records still
equal the spawn sweep's.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from pact_drake.reasoning.backends.server import free_port

from tests.fixtures.records import read_records

pytestmark = pytest.mark.slow
ray = pytest.importorskip("ray", reason="the 'cluster' extra (ray[default]) is not installed")

BIN = Path(sys.executable).parent
SWEEP = ["--methods", "No-Ask,ASK-RL", "--settings", "same_person_same_scene", "--types", "1",
         "--seeds", "0", "--fidelity", "none", "--days", "1", "--steps-per-day", "12",
         "--no-report", "--no-progress"]
RUN_NAMES = ("type1/same_person_same_scene/No-Ask/seed0",
             "type1/same_person_same_scene/ASK-RL/seed0")
READY = "will now block forever"


class LocalCluster:
    """``ray start`` head and worker nodes on 127.0.0.1 (see the module docstring)."""

    def __init__(self) -> None:
        # short: Ray's Unix socket paths live under it (108 characters at most)
        self.tmp = Path(tempfile.mkdtemp(prefix="ray", dir="/tmp"))
        token = self.tmp / "auth_token"
        token.write_text(secrets.token_hex(32))
        token.chmod(0o600)
        self.env = {**os.environ, "RAY_AUTH_TOKEN_PATH": str(token),
                    "RAY_USAGE_STATS_ENABLED": "0", "HF_HUB_OFFLINE": "1",
                    "TRANSFORMERS_OFFLINE": "1"}
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.nodes: list[tuple[subprocess.Popen, Path]] = []

    def _start(self, *args: str, name: str) -> subprocess.Popen:
        log = self.tmp / f"{name}.log"
        with open(log, "wb") as f:
            proc = subprocess.Popen(
                [str(BIN / "ray"), "start", *args, "--node-ip-address", "127.0.0.1",
                 "--num-cpus", "1", "--disable-usage-stats", "--block"],
                stdout=f, stderr=subprocess.STDOUT, env=self.env, start_new_session=True)
        self.nodes.append((proc, log))
        deadline = time.monotonic() + 180
        while READY not in log.read_text(errors="replace"):
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"ray start {name} failed:\n{log.read_text()[-3000:]}")
            time.sleep(1)
        return proc

    def start(self) -> LocalCluster:
        self._start("--head", "--port", str(self.port), "--temp-dir", str(self.tmp),
                    "--include-dashboard", "false", name="head")
        self._start("--address", self.address, name="node")
        self.wait_for_nodes(2)
        return self

    def alive_nodes(self) -> int:
        code = (f"import ray; ray.init(address='{self.address}', logging_level='ERROR'); "
                "print(sum(n['Alive'] for n in ray.nodes()))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=self.env, timeout=120)
        return int(out.stdout.strip().splitlines()[-1]) if out.returncode == 0 else -1

    def wait_for_nodes(self, n: int, timeout_s: float = 120) -> None:
        deadline = time.monotonic() + timeout_s
        while (alive := self.alive_nodes()) != n:
            if time.monotonic() > deadline:
                raise RuntimeError(f"{alive} Ray nodes alive, expected {n}")
            time.sleep(2)

    def kill_node(self, index: int) -> list[int]:
        """SIGKILL a node: its ``ray start`` process and every descendant (raylet, workers),
        found through /proc, since Ray's workers need not share its process group. Returns
        the killed pids, none of which is left running."""
        proc, _ = self.nodes[index]
        pids = [proc.pid, *_descendants(proc.pid)]
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 30
        while (alive := [p for p in pids[1:] if _running(p)]) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not alive, f"processes of the killed node still run: {alive}"
        return pids

    def stop(self) -> None:
        for proc, _ in reversed(self.nodes):  # ray start --block stops its children
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGTERM)
        for proc, _ in self.nodes:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=30)
        for proc, _ in self.nodes:  # anything of these sessions still running
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, signal.SIGKILL)
        shutil.rmtree(self.tmp, ignore_errors=True)


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` in the process tree, from /proc."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, ValueError, IndexError):
            fields = stat.read_text().rpartition(")")[2].split()
            children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def _running(pid: int) -> bool:
    """True while ``pid`` exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except OSError:
        return False
    return state != "Z"


def _benchmark(out: Path, *extra: str, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen([str(BIN / "pact-drake"), "benchmark", *SWEEP, "--out", str(out),
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, env=env or {**os.environ, "HF_HUB_OFFLINE": "1"})


def _finish(proc: subprocess.Popen, timeout_s: float = 900) -> str:
    out, _ = proc.communicate(timeout=timeout_s)
    assert proc.returncode == 0, out[-4000:]
    return out


@pytest.fixture(scope="module")
def spawn_sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("spawn") / "sweep"
    _finish(_benchmark(out, "--workers", "2"))
    return out


@pytest.fixture(scope="module")
def cluster():
    c = LocalCluster()
    try:
        yield c.start()
    finally:
        c.stop()


def _same_records(a: Path, b: Path) -> None:
    for name in RUN_NAMES:
        ra, rb = read_records(a / name), read_records(b / name)
        assert len(ra) == 12 and ra == rb, name


def test_a_sweep_on_two_ray_nodes_matches_spawn_workers(cluster, spawn_sweep, tmp_path):
    out = tmp_path / "ray"
    t0 = time.perf_counter()
    _finish(_benchmark(out, "--ray-address", cluster.address, env=cluster.env))
    print(f"ray sweep: {time.perf_counter() - t0:.1f} s")
    index = json.loads((out / "sweep.json").read_text())
    assert [e["error"] for e in index] == [None, None]
    assert len({e["node"] for e in index}) == 2  # one episode on each node
    _same_records(out, spawn_sweep)


def _complete(run: Path) -> bool:
    with contextlib.suppress(OSError, ValueError):
        return json.loads((run / "meta.json").read_text()).get("status") == "complete"
    return False


def _started_by(run: Path) -> int | None:
    """The pid of the process that last started or resumed ``run`` (its episode.log)."""
    with contextlib.suppress(OSError):
        text = (run / "logs" / "episode.log").read_text()
        pids = re.findall(r" (?:started|resumed at step .*) \(host .*, pid (\d+)\)$", text, re.M)
        return int(pids[-1]) if pids else None
    return None


def _sweep_losing_node_1(cluster, out: Path) -> str | None:
    """Run the sweep and kill node 1 once the episode running there (a process of node 1
    started it) is past its first checkpoint and not finished; the driver's output, or
    None where that episode finished before it was seen mid-run."""
    driver = _benchmark(out, "--ray-address", cluster.address, env=cluster.env)
    try:
        deadline = time.monotonic() + 600
        while driver.poll() is None:
            assert time.monotonic() < deadline, "no episode on node 1 passed its first checkpoint"
            on_node_1 = set(_descendants(cluster.nodes[1][0].pid))
            for run in (out / n for n in RUN_NAMES):
                if _started_by(run) in on_node_1 and (run / "checkpoint").exists():
                    if _complete(run):
                        return None
                    killed = cluster.kill_node(1)
                    assert len(killed) >= 3, killed  # ray start, its raylet and at least one worker
                    return _finish(driver)
            time.sleep(0.05)
        _finish(driver)
        return None
    finally:
        if driver.poll() is None:
            driver.kill()
            driver.communicate()


def test_a_lost_node_is_retried_and_the_sweep_finishes(cluster, spawn_sweep, tmp_path):
    for attempt in range(3):
        out = tmp_path / f"ray_lost{attempt}"
        text = _sweep_losing_node_1(cluster, out)
        if text is not None:
            break
    else:
        pytest.fail("in 3 sweeps node 1's episode always finished before it was seen past its "
                    "first checkpoint: the node was never lost mid-episode")
    index = json.loads((out / "sweep.json").read_text())
    assert [e["error"] for e in index] == [None, None], text[-4000:]
    assert len({e["node"] for e in index}) == 1  # the lost episode finished on the head
    resumed = [n for n in RUN_NAMES if "resumed at step" in (out / n / "logs" /
                                                              "episode.log").read_text()]
    assert len(resumed) == 1, "the lost node's episode was not resumed from its checkpoint"
    _same_records(out, spawn_sweep)
