"""CLI conventions: help with choices, defaults and examples; ``benchmark --dry-run``;
one stance on existing output folders; ``--no-progress`` also quiets the embedding
model's loading bar and Drake's INFO lines."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from pact_drake.cli.main import main
from tests.fixtures.records import read_records

ROOT = Path(__file__).resolve().parents[1]
QUICK_RUN = ["run", "--method", "No-Ask", "--fidelity", "none", "--steps-per-day", "1",
             "--no-progress", "--no-report", "--no-mcap"]
QUICK_SWEEP = ["benchmark", "--methods", "No-Ask", "--settings", "same_person_same_scene",
               "--types", "1", "--seeds", "0", "--fidelity", "none", "--days", "1",
               "--steps-per-day", "1", "--no-progress", "--no-report"]


def _help(*argv: str, capsys) -> str:
    with pytest.raises(SystemExit) as exit_:
        main([*argv, "--help"])
    assert exit_.value.code == 0
    return capsys.readouterr().out


@pytest.mark.parametrize("command", ["run", "benchmark"])
def test_help_lists_choices_defaults_and_examples(command, capsys):
    text = _help(command, capsys=capsys)
    from pact_drake.catalog import list_scenes
    from pact_drake.run.protocol import SETTING_NAMES, valid_methods
    from pact_drake.run.validate import list_people

    flat = " ".join(text.split())
    for name in (*valid_methods(), *list_scenes(), *list_people(), *SETTING_NAMES):
        assert name in flat, name
    assert "(default: default)" in flat  # --scenario
    assert f"examples: pact-drake {command}" in flat
    if command == "benchmark":
        assert "(default: ASK-RL,No-Ask)" in flat and "(default: runs/benchmark)" in flat
        assert "--dry-run" in flat
    assert "(default: None)" not in flat and "(default: False)" not in flat


def test_building_the_parser_imports_no_reasoning():
    code = ("import sys; from pact_drake.cli.main import build_parser; build_parser(); "
            "print(sorted(m for m in sys.modules "
            "if m.startswith(('pact_drake.reasoning', 'torch'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, timeout=120, check=True).stdout
    assert out.strip() == "[]"  # --version and --help stay fast


def test_benchmark_dry_run_prints_the_sweep_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = ["benchmark", "--methods", "No-Ask,Random", "--settings", "same_person_same_scene",
            "--types", "1,2", "--seeds", "0-1", "--fidelity", "none", "--days", "2",
            "--steps-per-day", "3", "--out", str(out), "--dry-run"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    lines = [ln for ln in text.splitlines() if ln.startswith("  ")]
    assert len(lines) == 8  # 2 methods x 2 types x 2 seeds
    assert all("2 d x 3 steps = 6 steps" in ln and "fidelity none" in ln for ln in lines)
    assert str(out / "type2/same_person_same_scene/Random/seed1") in text
    assert "8 episodes, 48 steps" in text
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_dry_run_validates_like_a_real_sweep(tmp_path, capsys):
    code = main(["benchmark", "--methods", "No-Such-Method", "--out", str(tmp_path / "s"),
                 "--dry-run"])
    assert code == 2 and "No-Such-Method" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_a_folder_of_other_files_is_refused_and_kept(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep me")
    for command in (QUICK_RUN, QUICK_SWEEP):
        assert main([*command, "--out", str(folder)]) == 2
        err = capsys.readouterr().err
        assert "is not empty" in err and "--resume" in err and "--overwrite" in err
        assert main([*command, "--out", str(folder), "--overwrite"]) == 2
        assert "not pact-drake output" in capsys.readouterr().err
        assert main([*command, "--out", str(folder), "--resume", "--overwrite"]) == 2
    assert [p.name for p in folder.iterdir()] == ["notes.txt"]


def test_run_refuses_an_existing_run_unless_resume_or_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    assert main([*QUICK_RUN, "--out", str(out)]) == 0
    records = (out / "records.jsonl").read_bytes()
    same = read_records(out)
    (out / "marker").write_text("x")
    assert main([*QUICK_RUN, "--out", str(out)]) == 2
    assert "holds a run" in capsys.readouterr().err
    assert main([*QUICK_RUN, "--out", str(out), "--resume"]) == 0  # complete: kept as is
    assert (out / "marker").exists() and (out / "records.jsonl").read_bytes() == records
    assert main([*QUICK_RUN, "--out", str(out), "--overwrite"]) == 0
    assert not (out / "marker").exists()
    assert read_records(out) == same  # the same run again, fresh


@pytest.mark.slow
def test_benchmark_takes_the_same_stance(tmp_path, capsys):
    out = tmp_path / "sweep"
    assert main([*QUICK_SWEEP, "--out", str(out)]) == 0
    run_dir = out / "type1/same_person_same_scene/No-Ask/seed0"
    records = (run_dir / "records.jsonl").read_bytes()
    same = read_records(run_dir)
    (run_dir / "marker").write_text("x")
    assert main([*QUICK_SWEEP, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "holds a sweep" in err and "--resume" in err and "--overwrite" in err
    assert main([*QUICK_SWEEP, "--out", str(out), "--resume"]) == 0
    assert (run_dir / "marker").exists() and (run_dir / "records.jsonl").read_bytes() == records
    assert main([*QUICK_SWEEP, "--out", str(out), "--overwrite"]) == 0
    assert not (run_dir / "marker").exists()
    assert read_records(run_dir) == same
    assert json.loads((out / "sweep.json").read_text())[0]["error"] is None


def _cli(*argv: str, cwd: Path) -> subprocess.CompletedProcess:
    # No embedding store: the model (and its loading bar) loads in every run.
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "TRANSFORMERS_OFFLINE": "1",
           "PACT_EMBEDDING_CACHE": "off"}
    for name in ("PACT_QUIET", "HF_HUB_DISABLE_PROGRESS_BARS", "TQDM_DISABLE"):
        env.pop(name, None)
    return subprocess.run([sys.executable, "-m", "pact_drake", *argv], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=600)


@pytest.mark.slow
def test_no_progress_silences_the_embedding_bar(tmp_path):
    argv = ["run", "--method", "No-Ask", "--fidelity", "none", "--steps-per-day", "1",
            "--no-report", "--no-mcap"]
    loud = _cli(*argv, "--out", str(tmp_path / "loud"), cwd=ROOT)
    assert loud.returncode == 0, loud.stderr
    assert "Loading weights" in loud.stderr and "step/s" in loud.stderr  # the control
    quiet = _cli(*argv, "--out", str(tmp_path / "quiet"), "--no-progress", cwd=ROOT)
    assert quiet.returncode == 0, quiet.stderr
    assert "Loading weights" not in quiet.stderr and "it/s" not in quiet.stderr
    assert "step/s" not in quiet.stderr and "%|" not in quiet.stderr


def test_quiet_silences_drake_info_but_not_warnings():
    code = ("import sys, logging\n"
            "if sys.argv[1] == '1':\n"
            "    from pact_drake.run.quiet import quiet; quiet()\n"
            "from pydrake.geometry import Meshcat\n"
            "m = Meshcat()\n"
            "logging.getLogger('drake').warning('a drake warning')\n")
    runs = {q: subprocess.run([sys.executable, "-c", code, q], capture_output=True, text=True,
                              cwd=ROOT, timeout=300) for q in ("0", "1")}
    assert "INFO:drake:Meshcat listening" in runs["0"].stderr  # the control
    assert "INFO" not in runs["1"].stderr and "a drake warning" in runs["1"].stderr
