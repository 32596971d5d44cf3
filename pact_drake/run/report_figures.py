"""The report's figures, built as matplotlib Figures (:func:`build_figures`).

Conventions (what a reader of the paper expects):

* one colour per method from a qualitative palette (tab10, then ten ColorBrewer
  colours), the same in every figure of a report; ASK methods solid with circles,
  No-Ask and the other non-clarification baselines dashed with squares;
* means over seeds with 95% bands or bars clipped to the metric's range, exact
  bootstrap intervals below 5 seeds (:mod:`pact_drake.run.report_stats`);
* y-limits fixed to the metric's range ([0, 1], ASK rate [0, 100] %, gains [-1, 1]),
  never autoscaled; integer day ticks starting at day 1;
* no figure repeats another: intent accuracy (equal to intent F1 whenever one intent
  is kept per step) stays in the tables only; the pooled figures are drawn only when
  the runs span more than one (type, setting) cell; ASK policy quality is the
  per-day recall of the intent and the task questions against the judge's labels,
  not a second view of the ASK rate (their precision would repeat ask impact's F1
  gains: a needed question's answer fixes the intent or task, a needless one changes
  nothing).

Every plotted data line has ``gid="data"`` (reference lines do not), so tests can
compare what the figures show.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from pact_drake.run.protocol import SETTINGS, method_kind
from pact_drake.run.report_stats import QUALITY_KEYS, QUALITY_TITLES, ask_quality_by_day, grouped

GAIN_KEYS = ("semantic_similarity_gain", "intent_f1_gain", "task_f1_gain", "utility_gain")
GAIN_TITLES = ("Semantic similarity gain", "Intent F1 gain", "Task F1 gain", "Utility gain")
BY_DAY = (("intent_f1", "intent F1", "intent_f1_by_day.png"),
          ("task_f1", "task F1", "task_f1_by_day.png"),
          ("task_accuracy", "task accuracy (A_t)", "task_accuracy_by_day.png"),
          ("utility", "Clarification Utility U", "utility_by_day.png"))
UNIT = (0.0, 1.0)
GAIN_RANGE = (-1.0, 1.0)
PERCENT = (0.0, 100.0)
DATA = "data"  # gid of every plotted data line


def plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as pyplot

    return pyplot


# After tab10: ten more qualitative colours (ColorBrewer Paired / Dark2) that differ
# from tab10 and from each other by at least 0.14 in some RGB channel.
EXTRA_COLOURS = ("#000000", "#a6cee3", "#b2df8a", "#fb9a99", "#fdbf6f", "#cab2d6", "#1b9e77",
                 "#e6ab02", "#6a3d9a", "#b15928")


def palette(n: int) -> list[tuple[float, ...]]:
    """``n`` distinct qualitative colours: tab10, then :data:`EXTRA_COLOURS`."""
    from matplotlib.colors import to_rgb

    colours = list(plt().colormaps["tab10"].colors) + [to_rgb(c) for c in EXTRA_COLOURS]
    if n > len(colours):
        raise ValueError(f"the report's palette has {len(colours)} colours, {n} methods")
    return [tuple(c) for c in colours[:n]]


# Registered as ask policies or prompting methods, but they never ask a question.
NEVER_ASK = frozenset({"No-Ask", "Direct-Prompting"})


def clarifies(method: str) -> bool:
    """Whether a method asks clarification questions (drawn solid); No-Ask, Direct-
    Prompting and the baselines do not (dashed)."""
    return method_kind(method) == "ask" and method not in NEVER_ASK


def method_styles(methods: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Colour, line style and marker of each method (ASK solid, baselines dashed)."""
    out = {}
    n = len(methods)
    for i, (m, colour) in enumerate(zip(methods, palette(n), strict=True)):
        ask = clarifies(m)
        # Later methods are drawn on top with smaller markers: equal values stay visible.
        out[m] = {"color": colour, "linestyle": "-" if ask else "--",
                  "marker": "o" if ask else "s", "markersize": 3.5 + 2.5 * (n - 1 - i) / max(
                      n - 1, 1)}
    return out


def _day_axis(ax, days: Sequence[int]) -> None:
    """Integer day ticks 1..D with a little margin."""
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
    last = max(days) if days else 1
    ax.set_xlim(0.7, max(last, 1) + 0.3)
    ax.set_xlabel("day")


def _unit_axis(ax, label: str, limits: tuple[float, float] = UNIT) -> None:
    ax.set_ylim(*limits)
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)


def _band(ax, rows, value: str, method: str, style, bounds=UNIT) -> list[int]:
    """Mean over runs per day with its interval band; returns the days (1-based)."""
    xs, mean, lo, hi = grouped(rows, "day", value, bounds)
    days = [x + 1 for x in xs]
    ax.plot(days, mean, label=method, gid=DATA, clip_on=False, zorder=3, **style)
    ax.fill_between(days, lo, hi, color=style["color"], alpha=0.12, linewidth=0)
    return days


def _grid(cells: Sequence[tuple[int, str]], types, settings, *, width=4.2, height=3.1):
    fig, axes = plt().subplots(len(types), len(settings), squeeze=False,
                               figsize=(max(width * len(settings), 6.4),
                                        height * len(types) + 1.0))
    for i, t in enumerate(types):
        for j, s in enumerate(settings):
            ax = axes[i][j]
            ax.set_title(f"Type {t} - {SETTINGS[s].label}", fontsize=9)
            if (t, s) not in cells:
                ax.set_axis_off()
    return fig, axes


def _legend(fig, axes, y: float) -> None:
    handles: dict[str, Any] = {}
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="lower center",
                   bbox_to_anchor=(0.5, y), ncol=min(6, len(handles)), fontsize=8,
                   frameon=False)


INTERVAL_NOTE = ("Mean over seeds; bands: 95% interval (exact bootstrap below 5 seeds, "
                 "Student t from 5), clipped to the metric's range.")


def _finish(fig, axes, suptitle: str, note: str | None = INTERVAL_NOTE) -> Any:
    """Title on top; legend, then the note (wrapped to the width), at the bottom."""
    import textwrap

    width, height = fig.get_figwidth(), fig.get_figheight()
    fig.suptitle(suptitle, fontsize=10)
    lines = textwrap.wrap(note, int(width * 15)) if note else []
    note_h = 0.16 * len(lines) + (0.08 if lines else 0.0)
    if lines:
        fig.text(0.5, 0.06 / height, "\n".join(lines), ha="center", va="bottom", fontsize=7.5,
                 color="0.3")
    _legend(fig, axes, note_h / height)
    fig.tight_layout(rect=(0, (note_h + 0.35) / height, 1, 1))
    return fig


class FigureSet:
    """The runs of a report, grouped for plotting (``runs``: report.RunData)."""

    def __init__(self, runs, methods: Sequence[str], types: Sequence[int],
                 settings: Sequence[str]) -> None:
        self.runs, self.methods, self.types, self.settings = runs, list(methods), types, settings
        self.style = method_styles(self.methods)
        self.cells = [(t, s) for t in types for s in settings
                      if any((r.collaboration, r.setting) == (t, s) for r in runs)]

    def sel(self, t=None, s=None, m=None):
        return [r for r in self.runs if (t is None or r.collaboration == t)
                and (s is None or r.setting == s) and (m is None or r.method == m)]

    # --- per day, one panel per (type, setting) -------------------------------
    def by_day(self, value: str, label: str):
        fig, axes = _grid(self.cells, self.types, self.settings)
        for i, t in enumerate(self.types):
            for j, s in enumerate(self.settings):
                if (t, s) not in self.cells:
                    continue
                ax, days = axes[i][j], []
                for m in self.methods:
                    rows = [d for r in self.sel(t, s, m) for d in r.days]
                    if rows:
                        days += _band(ax, rows, value, m, self.style[m])
                _day_axis(ax, days)
                _unit_axis(ax, label)
        return _finish(fig, axes, f"{label} per day")

    def pooled_utility(self):
        fig, ax = plt().subplots(figsize=(6.4, 4.4))
        days = []
        for m in self.methods:
            rows = [d for r in self.sel(m=m) for d in r.days]
            if rows:
                days += _band(ax, rows, "utility", m, self.style[m])
        _day_axis(ax, days)
        _unit_axis(ax, "Clarification Utility U")
        return _finish(fig, np.array([ax]), "Clarification Utility U per day, all types and "
                                            "settings pooled")

    # --- accuracy against ASK rate ----------------------------------------------
    def _scatter(self, ax, runs) -> None:
        from pact_drake.run.report_stats import interval

        for m in self.methods:
            rs = [r.summary for r in runs if r.method == m]
            if not rs:
                continue
            x, xlo, xhi, _ = interval([r["ask_step_rate"] * 100 for r in rs], PERCENT)
            y, ylo, yhi, _ = interval([r["task_accuracy"] for r in rs], UNIT)
            st = self.style[m]
            ax.errorbar([x], [y], xerr=[[x - xlo], [xhi - x]], yerr=[[y - ylo], [yhi - y]],
                        fmt=st["marker"], color=st["color"], label=m, capsize=3,
                        markersize=st["markersize"] + 3, gid=DATA, clip_on=False, zorder=3)
        ax.set_xlim(-3, 103)
        ax.set_xlabel("ASK rate (% of steps with a question)")
        _unit_axis(ax, "task accuracy (mean A_t)", (0.0, 1.0))

    def scatter_pooled(self):
        fig, ax = plt().subplots(figsize=(6.4, 4.6))
        self._scatter(ax, self.runs)
        return _finish(fig, np.array([ax]), "Task accuracy vs ASK rate, all types and settings "
                                            "pooled",
                       "Mean over runs; bars: 95% interval (exact bootstrap below 5 runs, "
                       "Student t from 5), clipped to the axes' range.")

    def scatter_by_cell(self):
        fig, axes = _grid(self.cells, self.types, self.settings)
        for i, t in enumerate(self.types):
            for j, s in enumerate(self.settings):
                if (t, s) in self.cells:
                    self._scatter(axes[i][j], self.sel(t, s))
        return _finish(fig, axes, "Task accuracy vs ASK rate per type and setting",
                       "Mean over seeds; bars: 95% interval (exact bootstrap below 5 seeds, "
                       "Student t from 5), clipped to the axes' range.")

    # --- one cell: ASK over steps, ASK quality and impact per day ---------------
    def ask_usage(self, t: int, s: str, k: int, window: int):
        fig, axes = plt().subplots(1, 3, figsize=(13, 3.6), squeeze=False)
        panels = (("ma_intent", "Intent ASK"), ("ma_task", "Task ASK"),
                  ("ma_overall", "Any ASK (step with a question)"))
        for ax, (key, title) in zip(axes[0], panels, strict=True):
            for m in self.methods:
                y = _series_mean(self.sel(t, s, m), key)
                if y.size:
                    ax.plot(np.arange(1, y.size + 1), y, label=m, gid=DATA, clip_on=False,
                            zorder=3, **{**self.style[m], "marker": None, "markersize": 0})
            ax.set_title(f"{title}, {window}-step moving average", fontsize=9)
            ax.set_xlabel("interaction step")
            _unit_axis(ax, "fraction of steps asking")
        return _finish(fig, axes, f"ASK usage, type {t}, setting {k}: {SETTINGS[s].label}",
                       "Mean over seeds of each step's moving average.")

    def ask_quality(self, t: int, s: str, k: int):
        fig, axes = plt().subplots(1, len(QUALITY_KEYS), figsize=(4 * len(QUALITY_KEYS), 3.6),
                                   squeeze=False)
        quality = {id(r): ask_quality_by_day(r.records) for r in self.sel(t, s)}
        for ax, key, title in zip(axes[0], QUALITY_KEYS, QUALITY_TITLES, strict=True):
            days = []
            for m in self.methods:
                rows = [q for r in self.sel(t, s, m) for q in quality[id(r)]]
                if rows and any(np.isfinite(q[key]) for q in rows):
                    days += _band(ax, rows, key, m, self.style[m])
            _day_axis(ax, days)
            ax.set_title(title, fontsize=9)
            _unit_axis(ax, "fraction")
        return _finish(fig, axes, f"ASK policy quality against the judge's ask labels, type "
                                  f"{t}, setting {k}: {SETTINGS[s].label}",
                       INTERVAL_NOTE + " No point: no question asked (precision) or none "
                                       "needed (recall) that day.")

    def ask_impact(self, t: int, s: str, k: int):
        fig, axes = plt().subplots(1, 4, figsize=(16, 3.6), squeeze=False)
        for ax, key, title in zip(axes[0], GAIN_KEYS, GAIN_TITLES, strict=True):
            days = []
            for m in self.methods:
                rows = [g for r in self.sel(t, s, m) for g in r.gains_by_day]
                if rows and any(np.isfinite(g[key]) for g in rows):
                    days += _band(ax, rows, key, m, self.style[m], GAIN_RANGE)
            ax.axhline(0.0, color="k", lw=0.6)
            _day_axis(ax, days)
            ax.set_title(title, fontsize=9)
            _unit_axis(ax, "after minus before asking", GAIN_RANGE)
        return _finish(fig, axes, f"ASK impact, type {t}, setting {k}: {SETTINGS[s].label}",
                       INTERVAL_NOTE.replace("range", "range [-1, 1]")
                       + " No point: no question asked that day.")


def _series_mean(runs, key: str) -> np.ndarray:
    """Mean over runs (seeds) of a per-step series, truncated to the shortest."""
    arrays = [np.asarray(r.series[key]) for r in runs if len(r.series.get(key, ())) > 0]
    if not arrays:
        return np.zeros(0)
    n = min(a.size for a in arrays)
    return np.mean([a[:n] for a in arrays], axis=0)


def build_figures(runs, methods: Sequence[str], types: Sequence[int],
                  settings: Sequence[str], setting_names: Sequence[str],
                  window: int) -> dict[str, Any]:
    """Every figure of a report, by file name (the caller saves and closes them)."""
    fs = FigureSet(runs, methods, types, settings)
    figures: dict[str, Any] = {}
    for value, label, name in BY_DAY:
        figures[name] = fs.by_day(value, label)
    figures["accuracy_vs_ask_rate.png"] = fs.scatter_pooled()
    if len(fs.cells) > 1:  # with one cell these would repeat the figures above
        figures["accuracy_vs_ask_rate_by_setting.png"] = fs.scatter_by_cell()
        figures["daily_utility.png"] = fs.pooled_utility()
    for t, s in fs.cells:
        k = list(setting_names).index(s) + 1
        figures[f"ask_usage_c{t}_s{k}.png"] = fs.ask_usage(t, s, k, window)
        figures[f"ask_policy_quality_c{t}_s{k}.png"] = fs.ask_quality(t, s, k)
        figures[f"ask_impact_c{t}_s{k}.png"] = fs.ask_impact(t, s, k)
    return figures


__all__ = ["BY_DAY", "DATA", "GAIN_KEYS", "GAIN_TITLES", "NEVER_ASK", "FigureSet",
           "build_figures", "clarifies", "method_styles", "palette"]
