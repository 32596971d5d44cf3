"""Reports: every figure and table is written; the figures follow the paper's conventions
(fixed limits, integer days, one colour per method, ASK solid and baselines dashed,
clipped intervals) and none repeats another."""

from __future__ import annotations

import csv
import itertools
import json
from dataclasses import replace

import numpy as np
import pytest

from pact_drake.run import report
from pact_drake.run.run_dir import FORMAT_VERSION, RunDir, RunDirError
from pact_drake.world import CollaborationType
from tests.fixtures.step_records import hand_day


def _write_runs(root, days=2, methods=("ASK-RL", "No-Ask"), costs=None):
    """Two methods x two seeds x two types, one setting, hand-built records."""
    dirs = []
    for t in (1, 2):
        for method in methods:
            for seed in (0, 1):
                rd = RunDir(root / f"type{t}" / method / f"seed{seed}")
                meta = {"method": method, "setting": "same_person_same_scene",
                        "collaboration": t, "seed": seed}
                if costs is not None:
                    meta["question_costs"] = costs
                rd.create(meta, "random_seed: 0\n")
                step = 0
                for d in range(days):
                    for r in hand_day():
                        r = replace(r, day=d, step=step, method=method,
                                    collaboration=CollaborationType(t))
                        if method == "No-Ask" and seed == 1:  # another seed: no intent asks
                            r = replace(r, intent_stage=replace(r.intent_stage, asked=False))
                        rd.append_record(r)
                        step += 1
                dirs.append(rd)
    return dirs


def test_report_writes_every_figure_and_table(tmp_path):
    _write_runs(tmp_path / "sweep")
    files = report.make_report(tmp_path / "sweep", tmp_path / "out")
    names = {f.name for f in files}
    expected = {
        "intent_f1_by_day.png", "task_f1_by_day.png", "task_accuracy_by_day.png",
        "utility_by_day.png", "accuracy_vs_ask_rate.png", "daily_utility.png",
        "accuracy_vs_ask_rate_by_setting.png", "summary.md", "summary.csv", "runs.csv",
    }
    for t in (1, 2):
        expected |= {f"ask_usage_c{t}_s1.png", f"ask_policy_quality_c{t}_s1.png",
                     f"ask_impact_c{t}_s1.png"}
    assert expected <= names
    assert "intent_accuracy_by_day.png" not in names  # = intent F1 with one intent kept
    for f in files:
        assert f.exists() and f.stat().st_size > 0, f
        if f.suffix == ".png":
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summary_values_match_metrics(tmp_path):
    _write_runs(tmp_path / "sweep")
    report.make_report(tmp_path / "sweep", tmp_path / "out")
    rows = list(csv.DictReader(open(tmp_path / "out" / "summary.csv")))
    row = next(r for r in rows if r["method"] == "ASK-RL" and r["collaboration"] == "1")
    # two identical hand days per seed: task F1 3/5, U = 2 / (6 + 6) = 1/6, no spread
    assert float(row["task_f1"]) == pytest.approx(3 / 5)
    assert float(row["utility"]) == pytest.approx(1 / 6)
    assert float(row["utility_lo"]) == pytest.approx(float(row["utility_hi"]))
    assert row["n"] == "2"
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "| ASK-RL | 1 | same_person_same_scene | 2 |" in md


def test_incompatible_run_dir_is_refused(tmp_path):
    (rd,) = _write_runs(tmp_path / "sweep")[:1]
    meta = json.loads(rd.meta_path.read_text())
    meta["format_version"] = FORMAT_VERSION + 99
    rd.meta_path.write_text(json.dumps(meta))
    with pytest.raises(RunDirError, match="format version"):
        report.make_report(rd.path, tmp_path / "out")


def test_empty_sweep_is_a_clear_error(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="no run directories"):
        report.make_report(tmp_path / "empty", tmp_path / "out")


def test_summary_shows_labels_stage_rates_diagnostics_and_the_ceiling(tmp_path):
    """summary.md has the per-stage ASK rates, the label base rates, the fallback rates
    and, with Oracle-Ask, the ceiling check; the run's question costs reach U_w."""
    _write_runs(tmp_path / "sweep", methods=("ASK-RL", "Oracle-Ask"),
                costs={"intent": 0.5, "task": 2.0})
    report.make_report(tmp_path / "sweep", tmp_path / "out")
    md = (tmp_path / "out" / "summary.md").read_text()
    for col in ("ask_rate_intent", "ask_rate_task", "label_intent_ask_needed",
                "label_task_ask_needed", "fallback_rate", "parse_failure_rate",
                "intent_and_task_score"):
        assert col in md, col
    assert "## Ceiling check" in md and "| 1 | same_person_same_scene | 0.167 | 0.167 | yes |" in md
    rows = list(csv.DictReader(open(tmp_path / "out" / "summary.csv")))
    row = next(r for r in rows if r["method"] == "ASK-RL" and r["collaboration"] == "1")
    # hand day: A = 1, T = 3, K_i = 1, K_t = 2 -> U_w = 1 / (3 + 0.5 + 4) = 2/15 != U = 1/6
    assert float(row["utility_weighted"]) == pytest.approx(2 / 15)
    assert float(row["utility"]) == pytest.approx(1 / 6)
    assert float(row["label_task_ask_needed"]) == pytest.approx(2 / 3)


# --------------------------------------------------------------------------
# Figure conventions, read back from the matplotlib objects
# --------------------------------------------------------------------------


def _figures(root, **kw):
    """The report's figures (name -> matplotlib Figure) of hand-built runs under root."""
    from pact_drake.run.run_dir import find_run_dirs

    _write_runs(root, **kw)
    return report.figures_for([report.load_run(rd) for rd in find_run_dirs([root])])


def _data_lines(fig):
    return [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "data"]


@pytest.fixture(scope="module")
def hand_figures(tmp_path_factory):
    figures = _figures(tmp_path_factory.mktemp("sweep"), days=3)
    yield figures
    from pact_drake.run.report_figures import plt

    for fig in figures.values():
        plt().close(fig)


def test_fixed_limits_and_integer_day_ticks(hand_figures):
    for name, fig in hand_figures.items():
        for ax in fig.axes:
            if not ax.axison or not [ln for ln in ax.get_lines() if ln.get_gid() == "data"]:
                continue
            expected = (-1.0, 1.0) if name.startswith("ask_impact") else (0.0, 1.0)
            assert ax.get_ylim() == expected, (name, ax.get_title())
            if ax.get_xlabel() == "day":
                lo, hi = ax.get_xlim()
                ticks = [t for t in ax.get_xticks() if lo <= t <= hi]
                assert ticks and all(float(t).is_integer() for t in ticks), (name, ticks)
                assert lo > 0 and ticks[0] >= 1  # days are numbered from 1


def test_baselines_dashed_ask_methods_solid_one_colour_per_method(hand_figures):
    from matplotlib.colors import to_hex

    colours: dict[str, set] = {}
    for name, fig in hand_figures.items():
        for ax in fig.axes:
            for bars in ax.containers:  # the scatters' error bars: marker by kind
                method, (point, *_) = bars.get_label(), bars.lines
                assert point.get_marker() == ("o" if method == "ASK-RL" else "s"), name
                colours.setdefault(method, set()).add(to_hex(point.get_color()))
        if name.startswith("accuracy_vs_ask_rate"):
            continue
        for ln in _data_lines(fig):
            method, style = ln.get_label(), ln.get_linestyle()
            assert style == ("-" if method == "ASK-RL" else "--"), (name, method, style)
            colours.setdefault(method, set()).add(to_hex(ln.get_color()))
    assert set(colours) == {"ASK-RL", "No-Ask"}
    assert all(len(c) == 1 for c in colours.values())  # the same colour in every figure
    assert len({next(iter(c)) for c in colours.values()}) == 2


def test_palette_is_qualitative_and_distinct_for_every_method():
    from matplotlib.colors import to_rgb

    from pact_drake.run.protocol import valid_methods
    from pact_drake.run.report_figures import method_styles

    styles = method_styles(valid_methods())
    rgb = [np.array(to_rgb(s["color"])) for s in styles.values()]
    assert min(np.abs(a - b).max() for a, b in itertools.combinations(rgb, 2)) > 0.1
    assert styles["No-Ask"]["linestyle"] == "--" and styles["ASK-RL"]["linestyle"] == "-"
    assert styles["Direct-Prompting"]["linestyle"] == "--"


def test_one_run_scatter_is_not_autoscaled(tmp_path):
    """One run per method: the accuracy-vs-ASK-rate axes still span 0-100 % and 0-1."""
    from pact_drake.run.report_figures import plt

    figures = _figures(tmp_path / "sweep", methods=("ASK-RL",))
    fig = figures["accuracy_vs_ask_rate.png"]
    (ax,) = fig.axes
    assert ax.get_xlim() == (-3.0, 103.0) and ax.get_ylim() == (0.0, 1.0)
    for f in figures.values():
        plt().close(f)


def test_intervals_are_clipped_and_bootstrapped_below_five_seeds():
    from pact_drake.run import metrics
    from pact_drake.run.report_stats import exact_bootstrap, interval

    values = [1.0, 1.0, 0.8]
    _, t_lo, t_hi, _ = metrics.mean_ci(values)
    assert t_hi > 1.0 and t_lo < 0.8  # a t-interval leaves the metric's range at n = 3
    m, lo, hi, n = interval(values)
    assert (n, m) == (3, pytest.approx(14 / 15))
    assert (lo, hi) == pytest.approx(exact_bootstrap(np.array(values)))
    assert 0.8 <= lo < m < hi <= 1.0
    # From five seeds on: the t-interval, clipped to [0, 1].
    five = [1.0, 1.0, 1.0, 0.9, 0.5]
    _, t_lo, t_hi, _ = metrics.mean_ci(five)
    assert interval(five)[1:3] == pytest.approx((max(t_lo, 0.0), min(t_hi, 1.0)))
    assert interval([0.3]) == (0.3, 0.3, 0.3, 1)


def test_bands_stay_in_the_metric_range(hand_figures):
    from matplotlib.collections import PolyCollection

    checked = 0
    for name, fig in hand_figures.items():
        lo, hi = (-1.0, 1.0) if name.startswith("ask_impact") else (0.0, 1.0)
        for ax in fig.axes:
            for coll in ax.collections:
                if isinstance(coll, PolyCollection):
                    for path in coll.get_paths():
                        y = path.vertices[:, 1]
                        assert (y >= lo - 1e-12).all() and (y <= hi + 1e-12).all(), name
                        checked += 1
    assert checked > 0


def test_a_one_cell_report_draws_no_pooled_copies(tmp_path):
    """One type and one setting: the pooled figures would repeat the per-cell ones."""
    from pact_drake.run.report_figures import plt
    from pact_drake.run.run_dir import find_run_dirs

    _write_runs(tmp_path / "sweep")
    runs = [report.load_run(rd) for rd in find_run_dirs([tmp_path / "sweep" / "type1"])]
    figures = report.figures_for(runs)
    assert "daily_utility.png" not in figures
    assert "accuracy_vs_ask_rate_by_setting.png" not in figures
    assert "utility_by_day.png" in figures and "ask_usage_c1_s1.png" in figures
    for f in figures.values():
        plt().close(f)


# --------------------------------------------------------------------------
# No figure repeats another, on a real (fidelity none) sweep
# --------------------------------------------------------------------------


def _curves_of(ax) -> set[tuple]:
    """What a panel shows: every data line's (label, ((x, y), ...)), NaNs as None."""
    out = set()
    for ln in ax.get_lines():
        if ln.get_gid() != "data":
            continue
        xy = tuple((round(float(x), 9), None if not np.isfinite(y) else round(float(y), 9))
                   for x, y in zip(ln.get_xdata(), ln.get_ydata(), strict=True))
        out.add((ln.get_label(), xy))
    return out


def _curves(fig) -> set[tuple]:
    """What a figure shows: the data lines of all its panels."""
    return {c for ax in fig.axes for c in _curves_of(ax)}


@pytest.fixture(scope="module")
def real_sweep(tmp_path_factory):
    """ASK-RL, No-Ask and Oracle x 2 seeds, one type and setting, 2 days of 12 steps, at
    fidelity none: the records run_episode writes. Oracle is there because its own guesses
    are right: where a method's guesses never are (the default person's remaining tasks),
    its task accuracy is its task-question recall, and the two figures coincide."""
    from pact_drake.run.episode import run_episode
    from pact_drake.run.protocol import plan_protocol

    root = tmp_path_factory.mktemp("real")
    specs = plan_protocol(["ASK-RL", "No-Ask", "Oracle"], ["same_person_same_scene"], [1],
                          [0, 1], days=2, steps_per_day=12, fidelity="none")
    for spec in specs:
        run_episode(spec.load(), root / spec.run_name, progress=False)
    return root


@pytest.mark.slow
def test_each_figure_shows_what_no_other_does(real_sweep):
    from pact_drake.run.report_figures import plt
    from pact_drake.run.run_dir import find_run_dirs

    runs = [report.load_run(rd) for rd in find_run_dirs([real_sweep])]
    assert len(runs) == 6 and all(len(r.records) == 24 for r in runs)
    figures = report.figures_for(runs)
    shown = {name: _curves(fig) for name, fig in figures.items()}
    for name, curves in shown.items():
        assert curves, f"{name} shows no data"
    for a, b in itertools.permutations(shown, 2):
        assert not shown[a] <= shown[b], f"{a} repeats what {b} shows"
    panels = {(name, ax.get_title()): frozenset(_curves_of(ax)) for name, fig in
              figures.items() for ax in fig.axes if _curves_of(ax)}
    for a, b in itertools.combinations(panels, 2):
        assert panels[a] != panels[b], f"panel {a} repeats panel {b}"
    # Why ask_policy_quality draws no intent precision: an answer fixes the intent, so it
    # is ask_impact's intent F1 gain but where the robot's guess before asking was partly
    # right (then the gain is larger). They agree on most run-days where the robot asked
    # an intent question (both here: ASK-RL asks none from day 1 on).
    from pact_drake.run.report_stats import ask_quality_by_day

    pairs = [(q["intent_ask_precision"], g["intent_f1_gain"]) for r in runs
             for q, g in zip(ask_quality_by_day(r.records), r.gains_by_day, strict=True)]
    finite = [(p, g) for p, g in pairs if np.isfinite(p)]
    assert len(finite) >= 2
    assert sum(p == pytest.approx(g) for p, g in finite) > len(finite) / 2
    # The two duplicates the issue names are gone: intent accuracy equals intent F1 in
    # these runs, and the ASK policy quality is no second view of the ASK rate.
    assert all(d["intent_accuracy"] == d["intent_f1"] for r in runs for d in r.days)
    assert "intent_accuracy_by_day.png" not in figures
    usage = {y for _, xy in shown["ask_usage_c1_s1.png"] for y in xy}
    quality = {y for _, xy in shown["ask_policy_quality_c1_s1.png"] for y in xy}
    assert usage != quality
    for fig in figures.values():
        plt().close(fig)
