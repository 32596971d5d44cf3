"""The run directory: layout, format version, records, checkpoints.

Layout of one episode's directory::

    RUN_DIR/
      meta.json          format version, run id, method, setting, type, seed,
                         fidelity, status (running | complete), timestamps
      scenario.yaml      the resolved scenario (what actually ran)
      records.jsonl      one StepRecord per line (world.to_jsonable)
      checkpoint/        state after the last recorded step:
        state.json         next step index, record count, RNG states, the
                           simulated people's state, scene state, budget
        robot/             robot.save(...)
        COMPLETE           written last: the checkpoint is whole
      metrics/           summary.json, per_day.csv, per_step.csv
      figures/           PNG figures (report)
      logs/episode.log   started / resumed (host, pid), step errors, interruptions

A checkpoint is written into ``checkpoint.tmp`` and swapped in with renames;
the one before it is kept as ``checkpoint.prev``, so a kill at any moment leaves a
whole checkpoint, and a damaged newest one falls back to the previous one.
``records.jsonl`` may hold lines past the checkpoint resumed from (killed between
the append and the swap, or a fallback): resuming moves them to
``records.past-checkpoint.jsonl`` (the resumed run writes them again), so nothing
is counted twice and no record is deleted.

Safety: a fresh run never reuses a directory that holds records or a checkpoint
(:meth:`RunDir.prepare`); a resume with records but no whole checkpoint is refused
(nothing is truncated); a directory written by another ``FORMAT_VERSION`` is
refused with a message naming both versions; every unreadable file is named.
Status in meta.json: ``running``, ``complete``, ``interrupted`` (Ctrl-C) or
``failed`` (an exception in the loop).
"""

from __future__ import annotations

import contextlib
import csv
import datetime as _dt
import json
import os
import pickle
import shutil
import socket
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from pact_drake.world import StepRecord, from_jsonable, to_jsonable

FORMAT_VERSION = 1
META = "meta.json"
SCENARIO = "scenario.yaml"
RECORDS = "records.jsonl"
CHECKPOINT = "checkpoint"
STATE = "state.json"
COMPLETE = "COMPLETE"
PAST_CHECKPOINT = "records.past-checkpoint.jsonl"
# Newest first: a whole .tmp was killed between being marked whole and swapped in;
# .prev is the checkpoint before the current one (.old: written by older versions).
CHECKPOINT_NAMES = (CHECKPOINT + ".tmp", CHECKPOINT, CHECKPOINT + ".prev", CHECKPOINT + ".old")


class RunDirError(RuntimeError):
    """A run directory that cannot be used (wrong version, missing files)."""


class FormatVersionError(RunDirError):
    """A run directory written by another run-directory format version."""


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def process_label() -> str:
    """``host H, pid P``: the process that starts or resumes a run (a sweep's runs can
    spread over the nodes of a cluster), for its log."""
    return f"host {socket.gethostname()}, pid {os.getpid()}"


def _write_json(path: Path, data: Any) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class RunDir:
    """One episode's directory (see the module docstring)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    # --- paths ------------------------------------------------------------
    @property
    def meta_path(self) -> Path:
        return self.path / META

    @property
    def records_path(self) -> Path:
        return self.path / RECORDS

    @property
    def scenario_path(self) -> Path:
        return self.path / SCENARIO

    @property
    def checkpoint_path(self) -> Path:
        return self.path / CHECKPOINT

    @property
    def metrics_dir(self) -> Path:
        return self.path / "metrics"

    @property
    def figures_dir(self) -> Path:
        return self.path / "figures"

    @property
    def log_path(self) -> Path:
        return self.path / "logs" / "episode.log"

    def exists(self) -> bool:
        return self.meta_path.exists()

    # --- meta -------------------------------------------------------------
    def read_meta(self) -> dict[str, Any]:
        if not self.meta_path.exists():
            raise RunDirError(f"{self.path} is not a run directory (no {META})")
        try:
            meta = json.loads(self.meta_path.read_text())
        except json.JSONDecodeError as e:
            raise RunDirError(f"{self.meta_path}: not valid JSON ({e})") from None
        version = meta.get("format_version")
        if version != FORMAT_VERSION:
            raise FormatVersionError(
                f"{self.path} was written by run-directory format version {version}; "
                f"this pact-drake reads version {FORMAT_VERSION}. Re-run the episode into a "
                "new directory (or use the pact-drake version that wrote it)."
            )
        return meta

    def holds_data(self) -> bool:
        """Records or a checkpoint are here (whatever meta.json says)."""
        has_records = self.records_path.is_file() and self.records_path.stat().st_size > 0
        return has_records or any((self.path / n).exists() for n in CHECKPOINT_NAMES)

    def create(self, meta: dict[str, Any], scenario_yaml: str) -> None:
        """Start a fresh run (the directory must hold no run, no records, no checkpoint)."""
        if self.exists():
            raise RunDirError(f"{self.path} already holds a run; pass --resume or a new --out")
        if self.path.exists() and not self.path.is_dir():
            raise RunDirError(f"{self.path} is a file, not a run directory; choose another --out")
        if self.holds_data():
            raise RunDirError(
                f"{self.path} holds records or a checkpoint but no {META}: it is not reused; "
                "move it away or choose a new --out")
        check_writable(self.path)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            (self.path / "logs").mkdir(exist_ok=True)
            self.scenario_path.write_text(scenario_yaml)
            self.records_path.touch()
            full = {"format_version": FORMAT_VERSION, "status": "running", "created": _now()}
            full.update(meta)
            _write_json(self.meta_path, full)
        except OSError as exc:
            raise RunDirError(f"{self.path}: cannot write the run directory: {exc}") from None

    def preflight(self, scenario_yaml: str, *, resume: bool) -> str | None:
        """Check, without writing, that a run can go here; a note for the user or None.

        Raises RunDirError for a file in the way, an unwritable folder, a run of
        another version or scenario, records or a checkpoint without meta.json, and an
        existing run without ``resume``. The note: ``resume`` with nothing to resume.
        """
        if self.path.exists() and not self.path.is_dir():
            raise RunDirError(f"{self.path} is a file, not a run directory; choose another --out")
        check_writable(self.path)
        if not self.exists():
            if self.holds_data():
                raise RunDirError(
                    f"{self.path} holds records or a checkpoint but no {META}: it is not "
                    "reused; move it away or choose a new --out")
            return f"nothing to resume in {self.path}: starting fresh" if resume else None
        self.read_meta()  # the version check
        if not self.holds_data():
            return (f"nothing to resume in {self.path} (no step was recorded): starting fresh"
                    if resume else None)
        if not resume:
            raise RunDirError(f"{self.path} already holds a run; pass --resume to continue it "
                              "or choose a new --out")
        try:
            old = self.scenario_path.read_text()
        except OSError as exc:
            raise RunDirError(f"{self.scenario_path}: cannot read: {exc}") from None
        diff = scenario_difference(old, scenario_yaml)
        if diff:
            raise RunDirError(
                f"{self.path} holds a run of a different scenario ({diff}); resume it with "
                f"the same scenario ({self.scenario_path}) or choose a new directory")
        return None

    def prepare(self, meta: dict[str, Any], scenario_yaml: str, *, resume: bool) -> str:
        """Make the directory ready for a run (see :meth:`preflight`): ``"fresh"`` or
        ``"resume"``. A leftover of a run that never recorded a step (meta.json and
        nothing else) is replaced by the fresh run.
        """
        self.preflight(scenario_yaml, resume=resume)
        if self.exists() and self.holds_data():
            return "resume"
        if self.exists():
            self.meta_path.unlink()
        self.create(meta, scenario_yaml)
        return "fresh"

    def update_meta(self, **fields: Any) -> None:
        meta = self.read_meta()
        meta.update(fields)
        meta["updated"] = _now()
        _write_json(self.meta_path, meta)

    # --- records ----------------------------------------------------------
    def append_record(self, record: StepRecord) -> None:
        line = json.dumps(to_jsonable(record), sort_keys=True)
        with open(self.records_path, "a") as f:
            f.write(line + "\n")
            f.flush()
            os.fsync(f.fileno())

    def read_records(self, limit: int | None = None) -> list[StepRecord]:
        return [from_jsonable(d) for d in self.read_record_dicts(limit)]

    def read_record_dicts(self, limit: int | None = None) -> list[dict]:
        if not self.records_path.exists():
            return []
        out = []
        with open(self.records_path) as f:
            for n, line in enumerate(f):
                if limit is not None and n >= limit:
                    break
                line = line.strip()
                if not line:
                    continue
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError:
                    if limit is None:  # a torn last line from a kill: stop there
                        break
                    raise RunDirError(f"{self.records_path}: line {n + 1} is not JSON") from None
        return out

    def scan_records(self) -> tuple[list[dict], list[str]]:
        """Every readable record and a problem per unreadable line (report, view).

        A torn last line (a kill mid-write) reads as ``"line N is torn"``; a bad
        line inside the file as ``"line N is not JSON"``.
        """
        if not self.records_path.exists():
            return [], []
        out: list[dict] = []
        problems: list[str] = []
        try:
            lines = self.records_path.read_text().splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            return [], [f"{self.records_path}: cannot read: {exc}"]
        for n, line in enumerate(lines):
            if not line.strip():
                continue
            try:
                d = json.loads(line)
                if not isinstance(d, dict):
                    raise ValueError
                out.append(d)
            except ValueError:
                what = "is torn" if n == len(lines) - 1 else "is not JSON"
                problems.append(f"{self.records_path}: line {n + 1} {what}")
        return out, problems

    def truncate_records(self, n: int) -> None:
        """Keep the first ``n`` records; the lines past them go to ``PAST_CHECKPOINT``."""
        lines = self.records_path.read_text().splitlines(keepends=True) \
            if self.records_path.exists() else []
        keep = self.read_record_dicts(n)
        if len(keep) < n:
            raise RunDirError(
                f"{self.records_path} has {len(keep)} records, the checkpoint expects {n}"
            )
        past = [ln for ln in lines[n:] if ln.strip()]
        if not past:
            return
        with open(self.path / PAST_CHECKPOINT, "a") as f:
            f.writelines(ln if ln.endswith("\n") else ln + "\n" for ln in past)
            f.flush()
            os.fsync(f.fileno())
        tmp = self.records_path.with_name(RECORDS + ".tmp")
        with open(tmp, "w") as f:
            f.writelines(lines[:n])
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.records_path)

    # --- checkpoints ------------------------------------------------------
    def checkpoint_tmp(self) -> Path:
        """A fresh staging directory for the next checkpoint."""
        tmp = self.path / (CHECKPOINT + ".tmp")
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
        return tmp

    def commit_checkpoint(self, tmp: Path, state: dict[str, Any]) -> None:
        """Write ``state`` into ``tmp``, mark it whole, swap it in."""
        _write_json(tmp / STATE, state)
        (tmp / COMPLETE).write_text(_now())
        prev = self.path / (CHECKPOINT + ".prev")
        trash = self.path / (CHECKPOINT + ".trash")
        for stale in (trash, self.path / (CHECKPOINT + ".old")):
            if stale.exists():
                shutil.rmtree(stale)
        if prev.exists():
            os.replace(prev, trash)  # atomic: .prev is never seen half deleted
        if self.checkpoint_path.exists():
            os.replace(self.checkpoint_path, prev)
        os.replace(tmp, self.checkpoint_path)
        if trash.exists():
            shutil.rmtree(trash)

    def whole_checkpoints(self) -> list[Path]:
        """Every whole checkpoint directory, newest first (see ``CHECKPOINT_NAMES``)."""
        return [self.path / n for n in CHECKPOINT_NAMES
                if (self.path / n / COMPLETE).exists() and (self.path / n / STATE).exists()]

    def latest_checkpoint(self) -> Path | None:
        """The newest whole checkpoint directory, or None."""
        found = self.whole_checkpoints()
        return found[0] if found else None

    def read_checkpoint_state(self, ckpt: Path) -> dict[str, Any]:
        """``state.json`` of a checkpoint; a damaged one raises RunDirError naming it."""
        path = ckpt / STATE
        try:
            state = json.loads(path.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise RunDirError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None
        if not isinstance(state, dict) or not all(
                isinstance(state.get(k), int) for k in ("next_step", "records")):
            raise RunDirError(f"{path}: not a checkpoint state (needs integer next_step, "
                              "records)")
        return state

    def load_pickle(self, path: Path) -> Any:
        """A pickled checkpoint file; a damaged one raises RunDirError naming it."""
        try:
            with open(path, "rb") as f:
                return pickle.load(f)
        except Exception as exc:  # UnpicklingError, EOFError, OSError, ...
            raise RunDirError(f"{path}: unreadable ({type(exc).__name__}: {exc})") from None

    def restore_latest(self, restore: Callable[[Path], Any]) -> tuple[Any, Path | None, list[str]]:
        """Call ``restore(ckpt)`` on the newest whole checkpoint that it accepts.

        Returns ``(restore's result, the checkpoint, one note per checkpoint that
        failed)``; ``(None, None, notes)`` when none is whole or all fail. A failing
        ``restore`` must leave no state behind (build the episode inside it).
        """
        notes: list[str] = []
        for ckpt in self.whole_checkpoints():
            try:
                return restore(ckpt), ckpt, notes
            except Exception as exc:
                text = str(exc) if isinstance(exc, RunDirError) else \
                    f"{ckpt}: {type(exc).__name__}: {exc}"
                notes.append(text)
        return None, None, notes

    def refuse_records_without_checkpoint(self, notes: Sequence[str]) -> None:
        """Raise when records exist but no checkpoint could be restored (never truncate)."""
        n = len(self.read_record_dicts())
        if n == 0:
            return
        why = "; ".join(notes) if notes else "no whole checkpoint"
        raise RunDirError(
            f"{self.path}: records.jsonl holds {n} records but no checkpoint can be restored "
            f"({why}); nothing was changed. Resume needs a checkpoint: copy the records "
            "away and rerun into a new --out")

    def health(self) -> tuple[str, list[str], list[dict]]:
        """``(verdict, problems, readable record dicts)`` for reports and viewers.

        verdict: ``complete`` (every expected step recorded, every line readable),
        ``incomplete`` (fewer records than ``days x steps_per_day``: killed or still
        running; or status interrupted or failed) or ``damaged`` (an unreadable
        meta.json or record line, or more records than steps). Another format version
        raises :class:`FormatVersionError` (a newer pact-drake is needed, not a rerun).
        """
        try:
            meta = self.read_meta()
        except FormatVersionError:
            raise
        except RunDirError as exc:
            return "damaged", [str(exc)], []
        dicts, problems = self.scan_records()
        status = str(meta.get("status", "?"))
        expected = None
        with contextlib.suppress(KeyError, TypeError, ValueError):
            expected = int(meta["days"]) * int(meta["steps_per_day"])
        if expected is not None and len(dicts) > expected:
            problems.append(f"{len(dicts)} records, more than the {expected} steps of the run")
        if problems:
            return "damaged", problems, dicts
        reasons = []
        if expected is not None and len(dicts) < expected:
            reasons.append(f"{len(dicts)} of {expected} steps recorded")
        if status in ("interrupted", "failed") or (reasons and status != "complete"):
            reasons.insert(0, f"status '{status}'")
        return ("incomplete", reasons, dicts) if reasons else ("complete", [], dicts)

    def mark(self, status: str, **fields: Any) -> None:
        """Set meta.json's status (running, complete, interrupted, failed); never raises."""
        with contextlib.suppress(OSError, RunDirError):
            self.update_meta(status=status, **fields)

    # --- metrics ----------------------------------------------------------
    def write_metrics(self, summary: dict, per_day: Sequence[dict], per_step: Sequence[dict]):
        self.metrics_dir.mkdir(parents=True, exist_ok=True)
        _write_json(self.metrics_dir / "summary.json", summary)
        write_csv(self.metrics_dir / "per_day.csv", per_day)
        write_csv(self.metrics_dir / "per_step.csv", per_step)

    def log(self, message: str) -> None:
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.log_path, "a") as f:
            f.write(f"{_now()} {message}\n")


def write_csv(path: Path, rows: Sequence[dict]) -> None:
    """Rows of dicts as CSV (columns: the union of keys, first-seen order)."""
    cols: list[str] = []
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)


def find_run_dirs(paths: Iterable[str | Path]) -> list[RunDir]:
    """Every run directory at or below the given paths (sorted, unique)."""
    found: dict[Path, RunDir] = {}
    for p in paths:
        p = Path(p)
        if (p / META).exists():
            found[p.resolve()] = RunDir(p)
            continue
        if not p.exists():
            raise RunDirError(f"{p}: no such run or sweep directory")
        for meta in p.rglob(META):
            with contextlib.suppress(OSError):
                found[meta.parent.resolve()] = RunDir(meta.parent)
    return [found[k] for k in sorted(found)]


def check_writable(path: str | Path) -> None:
    """Raise RunDirError unless ``path`` can be created or written as a directory."""
    p = Path(path)
    probe = p
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise RunDirError(f"{p}: cannot write there: {probe} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise RunDirError(f"{p}: cannot write there: {probe} is not writable")


def scenario_difference(old_yaml: str, new_yaml: str, limit: int = 3) -> str:
    """The first differing fields of two scenario YAML texts ('' when equal)."""
    import yaml

    if old_yaml == new_yaml:
        return ""
    try:
        old, new = yaml.safe_load(old_yaml), yaml.safe_load(new_yaml)
    except yaml.YAMLError:
        return "the stored scenario.yaml is not valid YAML"
    diffs: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            for k in list(a) + [k for k in b if k not in a]:
                walk(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
        elif a != b:
            diffs.append(f"{path or '<root>'}: {a!r} in the run, {b!r} now")

    walk(old, new, "")
    if not diffs:
        return ""
    return "; ".join(diffs[:limit]) + (f"; and {len(diffs) - limit} more"
                                        if len(diffs) > limit else "")
