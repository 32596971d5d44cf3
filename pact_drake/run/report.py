"""The paper's figures and summary tables from run directories.

``make_report(paths, out_dir)`` reads every run directory at or below
``paths`` (one episode each: its ``meta.json`` names method, setting, type
and seed; its ``records.jsonl`` holds the StepRecords) and writes the figures of
:mod:`pact_drake.run.report_figures` (conventions there: one colour per method,
ASK methods solid and baselines dashed, means over seeds with 95% intervals
clipped to the metric's range, exact bootstrap below 5 seeds, fixed y-limits,
integer day ticks):

* ``intent_f1_by_day.png``, ``task_f1_by_day.png``, ``task_accuracy_by_day.png``,
  ``utility_by_day.png``: rows = collaboration types, columns = settings; one curve
  per method per day (intent accuracy, equal to intent F1 when one intent is kept
  per step, is in the tables only);
* ``accuracy_vs_ask_rate.png``: task accuracy vs ASK rate per method over all runs;
  with more than one (type, setting) cell also ``accuracy_vs_ask_rate_by_setting.png``
  and ``daily_utility.png`` (U per day over every cell);
* per type ``c`` and setting ``s`` present: ``ask_usage_c{c}_s{s}.png`` (13-step
  moving averages of intent, task and any ASK over steps),
  ``ask_policy_quality_c{c}_s{s}.png`` (per day: precision and recall of the intent
  and task questions against the judge's ask labels) and ``ask_impact_c{c}_s{s}.png``
  (per-day semantic-similarity, intent-F1, task-F1 and utility gains after asking);
* ``summary.md`` and ``summary.csv``: headline metrics per method, type and
  setting (and over all), means with 95% t-intervals over seeds: the paper's
  metrics (intent/task F1 and accuracy, per-stage ASK rates, U = sum A_t /
  (T + K) with A_t the task-level assistance correctness, the cost-weighted
  U_w), then the judge's ask-label base rates per stage, the intent-and-task
  score and the prompting fallback / parse-failure / backend-error rates, then
  the ceiling check (Oracle-Ask's U against each asking method's, per type
  and setting) when Oracle-Ask ran; ``runs.csv``: one row per run. Every
  definition is in :mod:`pact_drake.run.metrics` and docs/metrics.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pact_drake.run import metrics
from pact_drake.run.protocol import SETTING_NAMES, method_kind
from pact_drake.run.report_figures import GAIN_KEYS, build_figures, clarifies, plt
from pact_drake.run.run_dir import RunDir, find_run_dirs, write_csv
from pact_drake.world import StepRecord


@dataclass
class RunData:
    """One episode's records and derived metrics."""

    method: str
    setting: str
    collaboration: int
    seed: int
    records: list[StepRecord]
    summary: dict = field(default_factory=dict)
    days: list[dict] = field(default_factory=list)
    series: dict = field(default_factory=dict)
    gains_by_day: list[dict] = field(default_factory=list)
    health: str = "complete"  # complete | incomplete | damaged (RunDir.health)
    problems: list[str] = field(default_factory=list)
    path: str = ""

    @property
    def key(self) -> dict:
        return {"method": self.method, "setting": self.setting,
                "collaboration": self.collaboration, "seed": self.seed}


def load_run(run: RunDir, costs: metrics.CostWeights | None = None) -> RunData:
    """Read one run directory and compute its metrics (from every readable record).

    A damaged or incomplete run loads too, with ``health`` and ``problems`` saying why;
    :func:`make_report` keeps such runs out of the aggregates by default.
    """
    from pact_drake.world import from_jsonable

    health, problems, dicts = run.health()
    meta = run.read_meta() if health != "damaged" or dicts else {}
    records: list[StepRecord] = []
    for n, d in enumerate(dicts):
        try:
            records.append(from_jsonable(d))
        except Exception as exc:  # a line that parses but is not a StepRecord
            health = "damaged"
            problems.append(f"{run.records_path}: record {n + 1} is not a step record "
                            f"({type(exc).__name__}: {exc})")
    if costs is None:
        costs = metrics.CostWeights(**meta.get("question_costs", {}))
    data = RunData(
        method=str(meta.get("method", records[0].method if records else "?")),
        setting=str(meta.get("setting", "?")),
        collaboration=int(meta.get("collaboration", int(records[0].collaboration)
                                   if records else 1)),
        seed=int(meta.get("seed", 0)),
        records=records,
        health=health,
        problems=list(problems),
        path=str(run.path),
    )
    compute(data, costs)
    return data


def set_aside(runs: Sequence[RunData], out: Path, include_incomplete: bool = False
              ) -> tuple[list[RunData], list[str]]:
    """The runs for the aggregates, and one line per incomplete or damaged run.

    By default such runs are left out (``include_incomplete`` keeps the incomplete
    ones; damaged runs are always left out); the lines go to ``out/excluded_runs.txt``.
    """
    kept, lines = [], []
    for r in runs:
        if r.health == "complete" or (include_incomplete and r.health == "incomplete"):
            kept.append(r)
            if r.health != "complete":
                lines.append(f"INCLUDED {r.health} run {r.path}: {'; '.join(r.problems)}")
            continue
        lines.append(f"LEFT OUT {r.health} run {r.path}: {'; '.join(r.problems)}")
    (out / "excluded_runs.txt").write_text("".join(line + "\n" for line in lines))
    return kept, lines


def compute(data: RunData, costs: metrics.CostWeights = metrics.UNIT_COSTS) -> RunData:
    recs = data.records
    data.summary = {**data.key, **metrics.summarize(recs, costs)}
    data.summary.update(metrics.post_ask_gains(recs))
    data.days = [{**data.key, **row} for row in metrics.per_day(recs, costs)]
    data.series = metrics.ask_series(recs)
    by_day: dict[int, list[StepRecord]] = {}
    for r in recs:
        by_day.setdefault(r.day, []).append(r)
    data.gains_by_day = [
        {**data.key, "day": d, **metrics.post_ask_gains(by_day[d])} for d in sorted(by_day)
    ]
    return data


# --------------------------------------------------------------------------
# Tables
# --------------------------------------------------------------------------


def _fmt(mean: float, lo: float, hi: float) -> str:
    if mean is None or math.isnan(mean):
        return "-"
    if math.isnan(lo) or lo == hi:
        return f"{mean:.3f}"
    return f"{mean:.3f} ± {(hi - lo) / 2:.3f}"


MAIN_COLUMNS = ("intent_f1", "task_f1", "intent_accuracy", "task_accuracy", "ask_rate_intent",
                "ask_rate_task", "ask_rate", "ask_step_rate", "utility", "utility_weighted",
                "physical_success")
DIAGNOSTIC_COLUMNS = ("label_intent_ask_needed", "label_task_ask_needed",
                      "intent_and_task_score", "fallback_rate", "parse_failure_rate",
                      "backend_error_rate")


def _table(rows: Sequence[dict], shown: Sequence[str]) -> list[str]:
    lines = ["| method | type | setting | n | " + " | ".join(shown) + " |",
             "|" + "---|" * (4 + len(shown))]
    for r in rows:
        cells = [_fmt(r[m], r[f"{m}_lo"], r[f"{m}_hi"]) for m in shown]
        lines.append(f"| {r['method']} | {r['collaboration']} | {r['setting']} | {r['n']} | "
                     + " | ".join(cells) + " |")
    return lines


def ceiling_rows(runs: Sequence[RunData], ceiling: str = "Oracle-Ask") -> list[dict]:
    """Per type and setting with the ceiling method: its mean U over seeds, each other
    asking method's, and whether the ceiling holds (U_ceiling >= U_m - 1e-9)."""
    out = []
    cells = sorted({(r.collaboration, r.setting) for r in runs if r.method == ceiling},
                   key=lambda c: (c[0], SETTING_NAMES.index(c[1])
                                  if c[1] in SETTING_NAMES else 99))
    for t, s in cells:
        sel = [r for r in runs if (r.collaboration, r.setting) == (t, s)]
        by_method: dict[str, list[float]] = {}
        for r in sel:
            if method_kind(r.method) == "ask" or r.method == ceiling:
                by_method.setdefault(r.method, []).append(r.summary["utility"])
        top = float(np.mean(by_method.pop(ceiling)))
        means = {m: float(np.mean(v)) for m, v in sorted(by_method.items())}
        out.append({"collaboration": t, "setting": s, "ceiling": top, "methods": means,
                    "holds": all(top >= u - 1e-9 for u in means.values())})
    return out


def ceiling_lines(runs: Sequence[RunData]) -> list[str]:
    rows = ceiling_rows(runs)
    if not rows:
        return []
    methods = sorted({m for r in rows for m in r["methods"]})
    lines = ["", "## Ceiling check: Oracle-Ask's U against the asking methods'", "",
             "Mean U over the seeds of each cell; Oracle-Ask asks exactly where a question",
             "puts A_t right, within the daily budget (the hindsight optimum of its day).", "",
             "| type | setting | Oracle-Ask | " + " | ".join(methods) + " | holds |",
             "|" + "---|" * (4 + len(methods))]
    for r in rows:
        cells = [f"{r['methods'][m]:.3f}" if m in r["methods"] else "-" for m in methods]
        lines.append(f"| {r['collaboration']} | {r['setting']} | {r['ceiling']:.3f} | "
                     + " | ".join(cells) + f" | {'yes' if r['holds'] else 'NO'} |")
    return lines


def summary_tables(runs: Sequence[RunData], out: Path, files: list[Path]) -> list[dict]:
    cols = list(metrics.HEADLINE_METRICS) + list(GAIN_KEYS)
    run_rows = [r.summary for r in runs]
    write_csv(out / "runs.csv", run_rows)
    files.append(out / "runs.csv")
    rows = metrics.aggregate(run_rows, ["method", "collaboration", "setting"], cols)
    overall = metrics.aggregate(
        [{**r, "collaboration": "all", "setting": "all"} for r in run_rows],
        ["method", "collaboration", "setting"], cols,
    )
    rows = rows + overall
    write_csv(out / "summary.csv", rows)
    files.append(out / "summary.csv")
    lines = [
        "# PACT summary",
        "",
        "Means with 95% t-interval half-widths over n runs (the seeds of a row; the",
        "'all' rows pool every type, setting and seed of a method). A_t = 1 iff the",
        "final task set is non-empty, every task is right and every remaining task is",
        "covered (one-to-one, whatever the intent); task_accuracy = mean A_t;",
        "U = sum A_t / (T + K); U_w weighs intent and task questions by the run's",
        "question costs. ask_rate is questions per step (ask_rate_intent + ask_rate_task),",
        "ask_step_rate the fraction of steps with a question; physical success is the",
        "fraction of executed goals that succeeded (\"-\": none executed, e.g. fidelity",
        "none, or no LLM decision for the rates below).",
        "",
        *_table(rows, MAIN_COLUMNS),
        "",
        "## Ask labels and prompting diagnostics",
        "",
        "label_*: the judge's offline ask labels, the fraction of steps whose stage",
        "needed a question (intent: the kept intents hold no judge-approved one; task:",
        "a kept task is wrong or none is kept). intent_and_task_score: intent correct",
        "and A_t (the stricter extra score, not U). Rates of the LLM decisions that fell",
        "back to the documented rule (parse failure or backend error).",
        "",
        *_table(rows, DIAGNOSTIC_COLUMNS),
    ]
    lines += ceiling_lines(runs)
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    files.append(out / "summary.md")
    return rows


# --------------------------------------------------------------------------
# Entry point
# --------------------------------------------------------------------------


def figures_for(runs: Sequence[RunData]) -> dict:
    """Every figure of ``runs`` by file name (matplotlib Figures; the caller closes
    them): the asking methods first, then the non-asking ones, each alphabetically."""
    methods = sorted({r.method for r in runs}, key=lambda m: (not clarifies(m), m))
    types = sorted({r.collaboration for r in runs})
    settings = [s for s in SETTING_NAMES if any(r.setting == s for r in runs)]
    unknown = sorted({r.setting for r in runs} - set(SETTING_NAMES))
    if unknown:
        raise ValueError(f"runs name unknown settings {unknown}; valid: {SETTING_NAMES}")
    return build_figures(runs, methods, types, settings, SETTING_NAMES,
                         metrics.MOVING_AVERAGE_WINDOW)


def make_report(
    paths: str | Path | Sequence[str | Path],
    out_dir: str | Path | None = None,
    *,
    runs: Sequence[RunData] | None = None,
    progress: bool = False,
    include_incomplete: bool = False,
    notes: list[str] | None = None,
) -> list[Path]:
    """Write every figure and table for the runs under ``paths``; return the files.

    ``out_dir`` defaults to ``<first path>/report``. ``runs`` (already
    loaded) skips reading the directories. Incomplete and damaged runs are named in
    ``excluded_runs.txt`` (and appended to ``notes``) and left out of the aggregates
    (``include_incomplete``: incomplete ones are kept).
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    if runs is None:
        run_dirs = find_run_dirs(paths)
        if not run_dirs:
            raise FileNotFoundError(f"no run directories under {', '.join(map(str, paths))}")
        it = run_dirs
        if progress:
            from tqdm import tqdm

            it = tqdm(run_dirs, desc="reading runs", unit="run")
        runs = [load_run(rd) for rd in it]
    out = Path(out_dir) if out_dir is not None else Path(paths[0]) / "report"
    out.mkdir(parents=True, exist_ok=True)
    runs, excluded = set_aside(runs, out, include_incomplete)
    if notes is not None:
        notes.extend(excluded)
    runs = [r for r in runs if r.records]
    if not runs:
        raise ValueError("no complete run with step records to report"
                         + (f" ({len(excluded)} incomplete or damaged: see "
                            f"{out / 'excluded_runs.txt'})" if excluded else ""))
    files: list[Path] = [out / "excluded_runs.txt"] if excluded else []

    for name, fig in figures_for(runs).items():
        fig.savefig(out / name, dpi=110)
        plt().close(fig)
        files.append(out / name)

    summary_tables(runs, out, files)
    return files
