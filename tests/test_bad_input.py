"""Bad input is refused before anything is written (issue 18, cases 5, 6, 8, 11, 13).

Every case runs ``pact-drake run --fidelity none`` in-process with one bad value and
checks: exit 2, one line ``error: ...`` naming the field (and the valid values where
there is a list), no traceback, no run folder (neither ``--out`` nor ``runs/``).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import yaml

from pact_drake.cli.main import main
from pact_drake.scenario import ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[1]
APARTMENT = ROOT / "models" / "scenes" / "apartment.yaml"
PERSON = ROOT / "models" / "people" / "person_01.yaml"


def _scene_file(tmp_path: Path, name: str, edit) -> Path:
    data = yaml.safe_load(APARTMENT.read_text())
    edit(data)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _person_file(tmp_path: Path, name: str, edit) -> Path:
    data = yaml.safe_load(PERSON.read_text())
    edit(data)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _overlapping(d):  # the fridge pushed into the kitchen counter and its objects
    for b in next(f for f in d["furniture"] if f["id"] == "fridge")["boxes"]:
        b["center"][0] += 1.0


def _floating(d):  # the kitchen counter's surface (and its objects) 1 m above the counter
    next(r for r in d["receptacles"] if r["id"] == "kitchen_counter")["center"][2] += 1.0


def _unknown_kind(d):
    d["objects"][0]["kind"] = "teapot_of_russell"


def _bad_trait(d):
    d["traits"]["openness"] = 9


def run_cli(args: list[str], capsys) -> tuple[int, str]:
    base = ["run", "--no-progress", "--no-report", "--no-mcap"]
    if not any("episode.fidelity" in a for a in args):  # --fidelity wins over --set
        base += ["--fidelity", "none"]
    if not any("steps" in a or "first_hour" in a for a in args):
        base += ["--steps-per-day", "1"]
    code = main([*base, *args])
    err = capsys.readouterr().err
    return code, err


def _assert_refused(code: int, err: str, *needles: str) -> None:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert "Traceback" not in err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for n in needles:
        assert n in lines[0], (n, lines[0])


BAD = [
    (["--days", "0"], ("episode.days", "1..")),
    (["--days", "-3"], ("episode.days",)),
    (["--steps-per-day", "0"], ("episode.steps_per_day", "1..15")),
    (["--steps-per-day", "99"], ("episode.steps_per_day", "1..15")),
    (["--scene", "atlantis"], ("station.scene", "apartment", "loft")),
    (["--person", "person_99"], ("episode.person", "person_01", "person_10")),
    (["--set", "episode.fidelity=holographic"], ("episode.fidelity", "physics", "none")),
    (["--collaboration", "3"], ("episode.collaboration", "1, 2")),
    (["--set", "episode.ask_budget=-1"], ("episode.ask_budget", ">= 0")),
    (["--seed", "-5"], ("random_seed",)),
    (["--setting", "on_the_moon"], ("episode.setting", "same_person_same_scene")),
    (["--method", "ASK-Telepathy"], ("episode.method", "ASK-RL")),
    (["--set", "episode.first_hour=30"], ("episode.first_hour",)),
    (["--set", "episode.first_hour=20", "--steps-per-day", "6"], ("episode.first_hour",)),
    (["--set", "station.time_step=-0.01"], ("station.time_step", "> 0")),
    (["--set", "episode.days=many"], ("episode.days", "int")),
    (["--set", "episode.nonsense=1"], ("nonsense", "days")),
    (["--set", "episode.llm_timeout_s=0"], ("episode.llm_timeout_s",)),
    (["--set", "episode.feedback=weekly"], ("episode.feedback", "end_of_day", "each_step")),
    (["--set", "episode.c_ask_task=-1"], ("episode.c_ask_task", ">= 0")),
    (["--set", "human.answers=telepathic"], ("human.answers", "paper", "conversational")),
    (["--set", "human.habits=1.5"], ("human.habits", "0..1")),
]


@pytest.mark.parametrize(("args", "needles"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_value_exits_2_and_leaves_no_folder(args, needles, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    code, err = run_cli([*args, "--out", str(out)], capsys)
    _assert_refused(code, err, *needles)
    assert not out.exists()
    code, err = run_cli(args, capsys)  # the default runs/... folder
    _assert_refused(code, err, *needles)
    assert not (tmp_path / "runs").exists()


@pytest.mark.parametrize(("maker", "edit", "needles"), [
    (_scene_file, _unknown_kind, ("station.scene", "teapot_of_russell", "valid kinds", "mug")),
    (_scene_file, _overlapping, ("station.scene", "scene rules", "fridge",
                                 "--allow-scene-violations")),
    (_scene_file, _floating, ("station.scene", "kitchen_counter", "outside")),
    (_person_file, _bad_trait, ("episode.person", "traits.openness")),
])
def test_bad_scene_or_person_file_exits_2(maker, edit, needles, tmp_path, capsys):
    path = maker(tmp_path, "bad", edit)
    flag = "--scene" if maker is _scene_file else "--person"
    out = tmp_path / "run"
    code, err = run_cli([flag, str(path), "--out", str(out)], capsys)
    _assert_refused(code, err, *needles)
    assert not out.exists()


def test_malformed_scene_yaml_exits_2(tmp_path, capsys):
    bad = tmp_path / "broken.yaml"
    bad.write_text("name: [unclosed\n")
    code, err = run_cli(["--scene", str(bad), "--out", str(tmp_path / "run")], capsys)
    _assert_refused(code, err, "station.scene", "broken.yaml")
    assert not (tmp_path / "run").exists()


def test_scene_violations_can_be_allowed_with_a_warning(tmp_path, capsys):
    """Case 6: --allow-scene-violations turns the refusal into a warning."""
    from pact_drake.run.validate import (
        ALLOW_VIOLATIONS_ENV,
        allow_scene_violations,
        validate_run,
    )

    path = _scene_file(tmp_path, "floating", _floating)
    scenario = load_scenario("default", [f"station.scene={path}", "episode.fidelity=none"])
    old = os.environ.get(ALLOW_VIOLATIONS_ENV)
    try:
        allow_scene_violations()
        validate_run(scenario)
        assert "kitchen_counter" in capsys.readouterr().err
    finally:
        if old is None:
            os.environ.pop(ALLOW_VIOLATIONS_ENV, None)
        else:
            os.environ[ALLOW_VIOLATIONS_ENV] = old
    with pytest.raises(ScenarioError, match="scene rules"):
        validate_run(scenario)


def test_own_scene_and_person_files_are_accepted(tmp_path):
    """Case 13: --scene FILE and --person FILE, the person's id differing from its path."""
    from pact_drake.run.validate import load_person, validate_run

    scene = _scene_file(tmp_path, "my_flat", lambda d: d.update(name="my_flat"))
    person = _person_file(tmp_path, "grandma", lambda d: d.update(id="person_77"))
    scenario = load_scenario("default", [f"station.scene={scene}", f"episode.person={person}",
                                         "episode.fidelity=none"])
    assert validate_run(scenario) is scenario
    assert load_person(str(person)).id == "person_77"


def test_out_pointing_at_a_file_exits_2(tmp_path, capsys):
    """Case 8: --out is a file: refused before anything runs."""
    target = tmp_path / "a_file"
    target.write_text("keep me")
    code, err = run_cli(["--out", str(target)], capsys)
    _assert_refused(code, err, str(target), "file")
    assert target.read_text() == "keep me"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_exits_2(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        code, err = run_cli(["--out", str(ro / "run")], capsys)
        _assert_refused(code, err, "not writable")
    finally:
        ro.chmod(0o755)


def test_unwritable_out_is_detected(tmp_path, monkeypatch):
    """Case 8 as root too: check_writable refuses a folder os.access says is read-only."""
    from pact_drake.run import run_dir

    monkeypatch.setattr(run_dir.os, "access", lambda path, mode: False)
    with pytest.raises(run_dir.RunDirError, match="not writable"):
        run_dir.check_writable(tmp_path / "new" / "run")


def test_show_checks_out_before_simulating(tmp_path, capsys, monkeypatch):
    """Case 8: show fails on a bad --out before building the station."""
    from pact_drake.cli import commands

    def boom(*a, **k):
        raise AssertionError("the station was built before the output was checked")

    monkeypatch.setattr(commands, "record_scene_html", boom)
    (tmp_path / "file").write_text("x")
    code = main(["show", "--out", str(tmp_path / "file" / "scene.html")])
    err = capsys.readouterr().err
    assert code == 2 and "is a file" in err and "Traceback" not in err
    code = main(["show", "--out", str(tmp_path)])
    assert code == 2 and "is a folder" in capsys.readouterr().err


def test_show_accepts_a_scene_file(tmp_path, capsys, monkeypatch):
    """Case 13: show takes a scene file (checked, then built)."""
    from pact_drake.cli import commands

    seen = []
    monkeypatch.setattr(commands, "record_scene_html",
                        lambda scenario, seconds: seen.append(scenario.station.scene) or "<h/>")
    scene = _scene_file(tmp_path, "my_flat", lambda d: d.update(name="my_flat"))
    assert main(["show", "--scene", str(scene), "--out", str(tmp_path / "o.html")]) == 0
    assert seen == [str(scene)] and (tmp_path / "o.html").read_text() == "<h/>"
    bad = _scene_file(tmp_path, "floating", _floating)
    assert main(["show", "--scene", str(bad), "--out", str(tmp_path / "b.html")]) == 2
    assert "scene rules" in capsys.readouterr().err and not (tmp_path / "b.html").exists()


def test_every_named_scenario_passes_the_range_checks():
    from pact_drake.scenario import list_scenarios, validate_ranges

    for name in list_scenarios():
        validate_ranges(load_scenario(name))


def test_view_of_a_missing_step_or_day_says_what_exists(tmp_path, capsys):
    """Case 13: view --step 999 names the steps that exist instead of printing nothing."""
    from dataclasses import replace

    from pact_drake.run.run_dir import RunDir
    from tests.fixtures.step_records import hand_day

    rd = RunDir(tmp_path / "run")
    rd.create({"method": "ASK-RL", "setting": "same_person_same_scene"}, "random_seed: 0\n")
    day = hand_day()
    for k, r in enumerate(day):
        rd.append_record(replace(r, step=k, day=0))
    assert main(["view", str(rd.path), "--step", "999"]) == 2
    err = capsys.readouterr().err
    assert f"no step 999 (steps 0..{len(day) - 1}, days 0..0)" in err
    assert main(["view", str(rd.path), "--day", "3"]) == 2
    assert "no day 3" in capsys.readouterr().err
    assert main(["view", str(rd.path), "--step", "1"]) == 0
    assert "step   1" in capsys.readouterr().out
