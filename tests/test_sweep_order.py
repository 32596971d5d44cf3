"""A parallel sweep starts its longest episodes first and reports in the specs' order."""

from __future__ import annotations

from pathlib import Path

from pact_drake.run.protocol import EpisodeSpec
from pact_drake.run.sweep import longest_first, run_specs


def note_start(spec_dict: dict, out_dir: str, resume: bool) -> dict:
    """A top-level runner (spawn workers import this module) that logs its start."""
    with open(Path(out_dir) / "started", "a") as f:
        f.write(f"{spec_dict['seed']}\n")
    return {"spec": spec_dict, "run_dir": str(Path(out_dir) / f"seed{spec_dict['seed']}"),
            "wall_time_s": 0.0, "steps": 1, "summary": None, "error": None}


def _spec(seed: int, days: int, steps_per_day: int | None = None) -> EpisodeSpec:
    return EpisodeSpec("No-Ask", "same_person_same_scene", 1, seed, days=days,
                       steps_per_day=steps_per_day, fidelity="none")


def test_the_episodes_with_most_steps_start_first():
    specs = [_spec(0, 1), _spec(1, 3), _spec(2, 2), _spec(3, 3), _spec(4, 1, steps_per_day=48)]
    assert longest_first(specs) == [4, 1, 3, 2, 0]  # 48, 36, 36, 24, 12 steps; ties kept
    assert longest_first([_spec(0, 2), _spec(1, 2)]) == [0, 1]


def test_a_sweep_runs_longest_first_and_reports_in_spec_order(tmp_path):
    specs = [_spec(0, 1), _spec(1, 3), _spec(2, 2)]
    outcomes = run_specs(specs, tmp_path, workers=1, progress=False, runner=note_start)
    assert (tmp_path / "started").read_text().split() == ["1", "2", "0"]
    assert [o.spec.seed for o in outcomes] == [0, 1, 2]


def print_unflushed(spec_dict: dict, out_dir: str, resume: bool) -> dict:
    """A runner whose last words sit in stdout's buffer when it returns."""
    print(f"worker of seed {spec_dict['seed']} done", end="")
    return note_start(spec_dict, out_dir, resume)


def test_a_worker_ends_quickly_without_losing_its_output(tmp_path, capfd, monkeypatch):
    """Workers skip the interpreter's teardown once the result is sent; what they wrote
    is flushed first (stdout is a file here and, without PYTHONUNBUFFERED, buffered)."""
    monkeypatch.delenv("PYTHONUNBUFFERED", raising=False)
    outcomes = run_specs([_spec(0, 1)], tmp_path, workers=1, progress=False,
                         runner=print_unflushed)
    assert outcomes[0].error is None
    assert "worker of seed 0 done" in capfd.readouterr().out
