"""The episode loop: every method runs, same seed same records, kill and resume.

None-fidelity episodes run the real simulated person, judge and robot (no
Drake); the physical episode (slow) runs the station and the executor too.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pact_drake.run import episode as episode_mod
from pact_drake.run.episode import run_episode
from pact_drake.run.run_dir import FORMAT_VERSION, RunDir, RunDirError
from pact_drake.scenario import load_scenario
from tests.fixtures.records import read_records

ROOT = Path(__file__).resolve().parents[1]


def _scenario(method="ASK-RL", days=1, steps=12, collaboration=1, fidelity="none",
              setting="same_person_same_scene", seed=0, name="default"):
    return load_scenario(name, [
        f"episode.method={method}", f"episode.days={days}", f"episode.steps_per_day={steps}",
        f"episode.collaboration={collaboration}", f"episode.fidelity={fidelity}",
        f"episode.setting={setting}", f"random_seed={seed}",
    ])




def _records(path: Path) -> list[dict]:
    return read_records(path)


def _methods():
    from pact_drake.reasoning.methods import METHODS, list_methods

    out = []
    for m in list_methods():
        needs_llm = getattr(METHODS[m], "needs_backend", False)
        out.append(pytest.param(m, marks=pytest.mark.llm) if needs_llm else m)
    return out


@pytest.mark.slow
def test_full_day_default_method_type1(tmp_path):
    """One full 12-step day of the default method: records, metrics, budget."""
    result = run_episode(_scenario(), tmp_path / "run", progress=False)
    recs = result.records
    assert len(recs) == 12
    assert [r.hour for r in recs] == list(range(9, 21))
    assert all(r.collaboration == 1 and r.outcome.fidelity == "none" for r in recs)
    assert all(r.observation.task_text for r in recs)  # Type 1 shows the first task's text
    assert all(not r.errors for r in recs), [r.errors for r in recs if r.errors]
    asked = sum(r.questions_asked for r in recs)
    assert asked <= load_scenario("default").episode.ask_budget
    assert result.summary["steps"] == 12
    assert (tmp_path / "run" / "metrics" / "summary.json").exists()
    assert json.loads((tmp_path / "run" / "meta.json").read_text())["status"] == "complete"


def test_type2_observation_hides_task_text(tmp_path):
    result = run_episode(_scenario(collaboration=2, steps=3), tmp_path / "run", progress=False)
    assert all(r.observation.task_text is None for r in result.records)
    assert all(len(r.need.tasks) == 5 for r in result.records)


@pytest.mark.slow
@pytest.mark.parametrize("method", _methods())
def test_one_day_every_method(tmp_path, method):
    from pact_drake.reasoning.methods import get_method

    # prompting methods call the in-process SmolLM2 up to 19 times a decision: one step
    steps = 1 if get_method(method).needs_backend else 3
    result = run_episode(_scenario(method=method, steps=steps), tmp_path / "run", progress=False)
    assert len(result.records) == steps
    assert all(not r.errors for r in result.records), [r.errors for r in result.records]
    assert {r.method for r in result.records} == {method}


@pytest.mark.slow
def test_same_seed_identical_records(tmp_path):
    sc = _scenario(days=2, steps=3, setting="diff_people_same_scene")
    run_episode(sc, tmp_path / "a", progress=False)
    run_episode(sc, tmp_path / "b", progress=False)
    a, b = _records(tmp_path / "a"), _records(tmp_path / "b")
    assert len(a) == 6 and a == b
    assert [r["person"] for r in a] == ["person_01"] * 3 + ["person_02"] * 3


@pytest.mark.slow
def test_different_seed_changes_needs(tmp_path):
    run_episode(_scenario(steps=4, seed=0), tmp_path / "a", progress=False)
    run_episode(_scenario(steps=4, seed=1), tmp_path / "b", progress=False)
    a, b = _records(tmp_path / "a"), _records(tmp_path / "b")
    assert [r["need"] for r in a] != [r["need"] for r in b]


class _Stop(Exception):
    pass


@pytest.mark.slow
def test_interrupt_and_resume_gives_identical_records(tmp_path):
    """Stop after step 4 (mid day 1), resume: the same records as one clean run.

    Three days of three steps: the resumed part includes a day end (learning
    on the day's data from before and after the cut) and a whole later day.
    """
    sc = _scenario(days=3, steps=3)
    run_episode(sc, tmp_path / "clean", progress=False)

    def stop(index):
        if index == 4:
            raise _Stop

    with pytest.raises(_Stop):
        run_episode(sc, tmp_path / "cut", progress=False, after_step=stop)
    assert len(_records(tmp_path / "cut")) == 5
    result = run_episode(sc, tmp_path / "cut", progress=False, resume=True)
    assert result.resumed_from == 5
    assert _records(tmp_path / "cut") == _records(tmp_path / "clean")


def _checkpointed_records(run: Path) -> int:
    """The record count of the run's newest whole checkpoint (0 if none yet)."""
    from pact_drake.run.run_dir import RunDir

    rd = RunDir(run)
    try:
        ckpt = rd.latest_checkpoint()
        return 0 if ckpt is None else int(rd.read_checkpoint_state(ckpt)["records"])
    except (OSError, ValueError, KeyError):  # caught mid-swap: look again
        return 0


@pytest.mark.slow
def test_killed_subprocess_resumes_identically(tmp_path):
    """SIGKILL a real run after a few steps, resume it, compare with a clean run."""
    sc_args = dict(days=1, steps=6)
    run_episode(_scenario(**sc_args), tmp_path / "clean", progress=False)
    code = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r}); "
        f"sys.path.insert(0, {str(ROOT / 'tests')!r})\n"
        "from test_episode import _scenario\n"
        "from pact_drake.run.episode import run_episode\n"
        f"run_episode(_scenario(days=1, steps=6), {str(tmp_path / 'cut')!r}, progress=False)\n"
    )
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "TRANSFORMERS_OFFLINE": "1"}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    records = tmp_path / "cut" / "records.jsonl"
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        if _checkpointed_records(tmp_path / "cut") >= 3:
            break
        time.sleep(0.05)
    assert proc.poll() is None, "the run finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    checkpointed = _checkpointed_records(tmp_path / "cut")
    assert 3 <= checkpointed < 6
    # records.jsonl may hold one line past the checkpoint (killed between the two).
    assert len(records.read_text().splitlines()) in (checkpointed, checkpointed + 1)
    result = run_episode(_scenario(**sc_args), tmp_path / "cut", progress=False, resume=True)
    assert result.resumed_from == checkpointed
    assert _records(tmp_path / "cut") == _records(tmp_path / "clean")
    log = (tmp_path / "cut" / "logs" / "episode.log").read_text()  # who ran it, and where
    host = socket.gethostname()
    assert f" started (host {host}, pid {proc.pid})\n" in log
    assert re.search(rf" resumed at step {checkpointed} from checkpoint[^\n]* "
                     rf"\(host {re.escape(host)}, pid {os.getpid()}\)\n", log)


def test_failing_component_is_recorded_and_the_episode_goes_on(tmp_path):
    from pact_drake.reasoning.config import RobotConfig
    from pact_drake.reasoning.methods import make_robot

    class Flaky:
        """The real robot, except that act raises at the second step."""

        def __init__(self, ep):
            self.inner = make_robot("ASK-RL", RobotConfig(), 0)
            self.calls = 0

        def act(self, *a, **k):
            self.calls += 1
            if self.calls == 2:
                raise RuntimeError("simulated planner crash")
            return self.inner.act(*a, **k)

        def __getattr__(self, name):
            return getattr(self.inner, name)

    result = run_episode(_scenario(steps=3), tmp_path / "run", progress=False,
                         robot_factory=Flaky)
    errs = [r.errors for r in result.records]
    assert errs[0] == () and errs[2] == ()
    assert any("robot: RuntimeError: simulated planner crash" in e for e in errs[1])
    assert result.records[1].feedback.assistance_score == 0.0
    assert "simulated planner crash" in (tmp_path / "run" / "logs" / "episode.log").read_text()


def test_a_first_task_the_robot_could_not_watch_leaks_nothing(tmp_path, monkeypatch):
    """A clip that fails to play: the step is recorded, the robot perceives nothing of it."""
    from pact_drake.run import episode as episode_mod

    real = episode_mod.make_embodiment

    def failing(*args, **kwargs):
        embodiment = real(*args, **kwargs)

        def perform(scene, first, **kw):
            raise RuntimeError("clip failed")

        embodiment.perform = perform
        return embodiment

    monkeypatch.setattr(episode_mod, "make_embodiment", failing)
    result = run_episode(_scenario(steps=2), tmp_path / "run", progress=False)
    for record in result.records:
        obs = record.observation
        assert any("first_task: RuntimeError: clip failed" in e for e in record.errors)
        assert obs.activity == "unknown" and obs.person_room == ""
        assert (obs.moved_object, obs.moved_to, obs.held_object, obs.interacted) == (None,) * 4
        assert obs.task_text == record.need.tasks[0].text  # Type 1 keeps the task's text


def test_resume_refuses_other_scenario_and_version(tmp_path):
    run_episode(_scenario(steps=2), tmp_path / "run", progress=False)
    with pytest.raises(RunDirError, match="different scenario"):
        run_episode(_scenario(steps=3), tmp_path / "run", progress=False)
    with pytest.raises(RunDirError, match="already holds a run"):
        run_episode(_scenario(steps=2), tmp_path / "run", progress=False, resume=False)
    meta = json.loads((tmp_path / "run" / "meta.json").read_text())
    meta["format_version"] = FORMAT_VERSION + 1
    (tmp_path / "run" / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(RunDirError, match="format version"):
        run_episode(_scenario(steps=2), tmp_path / "run", progress=False)


def test_cli_run_and_report(tmp_path, capsys):
    import argparse

    from pact_drake.cli import commands

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="cmd")
    for name, add, handler in commands.COMMANDS:
        p = sub.add_parser(name)
        add(p)
        p.set_defaults(handler=handler)
    out = tmp_path / "run"
    args = parser.parse_args(["run", "--fidelity", "none", "--steps-per-day", "2",
                              "--out", str(out), "--no-progress"])
    assert args.handler(args) == 0
    assert (out / "figures" / "task_f1_by_day.png").stat().st_size > 0
    assert (out / "scenario.yaml").exists() and (out / "records.jsonl").exists()
    args = parser.parse_args(["run", "--fidelity", "none", "--steps-per-day", "2",
                              "--out", str(out), "--no-progress"])
    assert args.handler(args) == 2  # exists, no --resume
    args = parser.parse_args(["run", "--method", "ASK-Telepathy", "--out", str(tmp_path / "x")])
    assert args.handler(args) == 2
    assert "valid methods" in capsys.readouterr().err
    args = parser.parse_args(["report", str(out), "--out", str(tmp_path / "rep")])
    assert args.handler(args) == 0
    assert (tmp_path / "rep" / "summary.md").exists()


@pytest.mark.slow
def test_sweep_workers_match_serial(tmp_path):
    from pact_drake.run.protocol import plan_protocol
    from pact_drake.run.sweep import run_specs

    specs = plan_protocol(["ASK-RL"], ["same_person_same_scene"], [1], [0, 1],
                          days=1, steps_per_day=2, fidelity="none")
    serial = run_specs(specs, tmp_path / "serial", workers=1, progress=False)
    parallel = run_specs(specs, tmp_path / "parallel", workers=2, progress=False)
    assert not any(o.error for o in serial + parallel), [o.error for o in serial + parallel]
    for s in specs:
        assert _records(tmp_path / "serial" / s.run_name) == \
            _records(tmp_path / "parallel" / s.run_name)


def test_ray_address_without_ray_is_a_clear_error(tmp_path):
    pytest.importorskip("pact_drake.run.sweep")
    try:
        import ray  # noqa: F401

        pytest.skip("ray is installed")
    except ImportError:
        pass
    from pact_drake.run.protocol import plan_protocol
    from pact_drake.run.sweep import run_specs

    specs = plan_protocol(["ASK-RL"], ["same_person_same_scene"], [1], [0], check=False)
    with pytest.raises(RuntimeError, match="needs Ray"):
        run_specs(specs, tmp_path, ray_address="auto", progress=False)


@pytest.mark.slow
def test_two_step_physical_episode(tmp_path):
    sc = _scenario(steps=2, fidelity="physics", name="quick")
    result = run_episode(sc, tmp_path / "run", progress=False)
    assert len(result.records) == 2
    for r in result.records:
        assert r.outcome.fidelity == "physics"
        assert r.observation.moved_object == r.need.tasks[0].object_id
        assert len(r.outcome.goals) == len(r.assistance.goals)


def test_move_object_keeps_other_objects():
    from pact_drake.catalog import list_scenes, load_scene

    cat = load_scene(list_scenes()[0])
    o, rec = cat.objects[0], cat.receptacles[-1]
    moved = episode_mod.move_object(cat, o.id, rec.id, (0.01, -0.02))
    assert moved.object(o.id).receptacle == rec.id and moved.object(o.id).xy == (0.01, -0.02)
    assert moved.objects[1:] == cat.objects[1:]


def test_run_dir_truncates_a_torn_line(tmp_path):
    rd = RunDir(tmp_path / "r")
    rd.create({"method": "x"}, "a: 1\n")
    with open(rd.records_path, "a") as f:
        f.write('{"a": 1}\n{"b": 2}\n{"c": ')
    assert len(rd.read_record_dicts()) == 2
    rd.truncate_records(1)
    assert rd.read_record_dicts() == [{"a": 1}]


def _scene_and_kinds():
    from pact_drake.catalog import list_scenes, load_object_kinds, load_scene

    return load_scene(list_scenes()[0]), load_object_kinds()


def test_perception_from_task_type1_and_type2():
    from pact_drake.run.perception import observe_task
    from pact_drake.world import CollaborationType, Task

    cat, _ = _scene_and_kinds()
    obj = cat.objects[0]
    target = next(r for r in cat.receptacles if r.id != obj.receptacle)
    t1 = Task("pick_place", "put it there", obj.id, obj.kind, obj.category, target.id,
              source=obj.receptacle)
    o1 = observe_task(day=0, hour=9, catalog=cat, collaboration=CollaborationType.PICK_PLACE,
                      task=t1)
    assert (o1.moved_object, o1.moved_from, o1.moved_to) == (obj.id, obj.receptacle, target.id)
    assert o1.task_text == "put it there" and o1.person_room == target.room
    assert o1.held_object is None and o1.activity == "pick_place"
    t2 = Task("activity", "read with it", obj.id, obj.kind, obj.category, target.id,
              motion="read")
    o2 = observe_task(day=0, hour=9, catalog=cat, collaboration=CollaborationType.FREE_FORM,
                      task=t2)
    assert o2.task_text is None  # Type 2: video only
    assert (o2.activity, o2.interacted, o2.held_object) == ("read", target.id, obj.id)

