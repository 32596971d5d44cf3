"""Intervals and per-day ASK quality for the report's figures.

* :func:`interval`: the mean of a metric over runs (seeds) with a 95% interval
  clipped to the metric's range: a Student-t interval from 5 runs on, an exact
  percentile bootstrap below (every one of the n**n resamples of n < 5 values, so
  no random numbers: the same runs give the same figure bit for bit). With 2-4 seeds
  a t-interval is wider than any value could be (t = 12.7 at n = 2) and runs off the
  metric's range; the bootstrap interval stays within the values seen.
* :func:`ask_quality_by_day`: per day and stage, the ASK precision (questions that
  the judge's label says were needed / questions) and recall (needed questions
  asked / needed), from the records' ``asked`` flags and ``*_ask_needed`` labels.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence

import numpy as np

from pact_drake.run import metrics
from pact_drake.world import StepRecord

BOOTSTRAP_BELOW = 5  # n < 5 runs: exact bootstrap; otherwise Student-t
UNIT_RANGE = (0.0, 1.0)


def exact_bootstrap(x: np.ndarray, confidence: float = 0.95) -> tuple[float, float]:
    """Percentile interval of the mean over all ``n**n`` resamples of ``x`` (n small)."""
    n = x.size
    means = np.array([x[list(idx)].mean() for idx in itertools.product(range(n), repeat=n)])
    alpha = (1 - confidence) / 2
    return float(np.quantile(means, alpha)), float(np.quantile(means, 1 - alpha))


def interval(values: Iterable[float], bounds: tuple[float, float] | None = UNIT_RANGE,
             confidence: float = 0.95) -> tuple[float, float, float, int]:
    """(mean, low, high, n) over the finite ``values``; the interval is clipped to
    ``bounds`` (None: unclipped). One value: low = high = mean; none: NaNs."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    n = int(x.size)
    if n == 0:
        return math.nan, math.nan, math.nan, 0
    m = float(x.mean())
    if n == 1:
        lo = hi = m
    elif n < BOOTSTRAP_BELOW:
        lo, hi = exact_bootstrap(x, confidence)
    else:
        _, lo, hi, _ = metrics.mean_ci(x.tolist(), confidence)
    if bounds is not None:
        lo, hi = max(lo, bounds[0]), min(hi, bounds[1])
    return m, lo, hi, n


def grouped(rows: Iterable[dict], key: str, value: str,
            bounds: tuple[float, float] | None = UNIT_RANGE
            ) -> tuple[list, list[float], list[float], list[float]]:
    """x, mean, low, high of ``value`` grouped by ``key`` (over runs)."""
    groups: dict = {}
    for r in rows:
        groups.setdefault(r[key], []).append(r.get(value, math.nan))
    xs = sorted(groups)
    stats = [interval(groups[x], bounds) for x in xs]
    return xs, [s[0] for s in stats], [s[1] for s in stats], [s[2] for s in stats]


# Drawn in ask_policy_quality_*.png. Intent ASK precision is computed but not drawn: an
# answer fixes the intent, so it equals ask_impact's intent F1 gain (every run tried);
# task precision likewise equalled the task F1 gain (a needed task question fixes the
# task, a needless one changes nothing) on the report test's sweep, so neither is drawn.
QUALITY_KEYS = ("intent_ask_recall", "task_ask_recall")
QUALITY_TITLES = ("Intent ASK recall (asked and needed / needed)",
                  "Task ASK recall (asked and needed / needed)")


def _ratio(a: int, b: int) -> float:
    return a / b if b else math.nan


def ask_quality_by_day(records: Sequence[StepRecord]) -> list[dict]:
    """One row per day: ``day`` and each stage's ``*_ask_precision`` and
    ``*_ask_recall`` (NaN where undefined: no question asked, or none needed)."""
    days: dict[int, list[StepRecord]] = {}
    for r in records:
        days.setdefault(r.day, []).append(r)
    rows = []
    for day in sorted(days):
        row: dict = {"day": day}
        for stage in ("intent", "task"):
            asked = [getattr(r, f"{stage}_stage").asked for r in days[day]]
            needed = [getattr(r.feedback, f"{stage}_ask_needed") for r in days[day]]
            hits = sum(a and b for a, b in zip(asked, needed, strict=True))
            row[f"{stage}_ask_precision"] = _ratio(hits, sum(asked))
            row[f"{stage}_ask_recall"] = _ratio(hits, sum(needed))
        rows.append(row)
    return rows


__all__ = ["QUALITY_KEYS", "QUALITY_TITLES", "ask_quality_by_day", "exact_bootstrap",
           "grouped", "interval"]
