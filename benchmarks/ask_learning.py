"""Does the robot learn when to ask? The PACT protocol at fidelity none (issue 15).

For every type x setting cell, over seeds, per method: U, task accuracy and
ASK rate with 95 % t intervals; the ASK rate on day 0 against the last day;
on the first day with a new person against the day before; asks by hour of
day; the fraction of days on which the budget ran out. Then each target of
issue 15 as met or missed, with its gap. ``--budgets`` runs the ask_budget
sweep for the learned methods instead (U and budget-bound day fraction).

    .venv/bin/python benchmarks/ask_learning.py [--seeds 0 1 2 3 4]
        [--methods No-Ask ASK-RL ...] [--types 1 2] [--settings ...] [--days N]
        [--budget 4] [--budgets 2 4 8 12 24] [--workers 1] [--out /tmp/ask_learning]
        [--set human.habits=0.5]   (any scenario override, for every run)

Decision latency and day-end training time are measured by benchmarks/reasoning.py.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
_HERE = Path(__file__).resolve().parent  # benchmarks/logging.py would shadow the stdlib's
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))

from pact_drake.run.protocol import SETTING_NAMES, plan_protocol  # noqa: E402
from pact_drake.run.report import RunData, load_run  # noqa: E402
from pact_drake.run.run_dir import RunDir  # noqa: E402
from pact_drake.run.sweep import run_specs  # noqa: E402

METHODS = ("No-Ask", "ASK-RL", "ASK-SFT", "ASK-L2D", "ASK-Conformal", "Oracle-Ask",
           "Direct-Finetuning", "Human-Context-Agnostic")
LEARNED = ("ASK-RL", "ASK-SFT", "ASK-L2D", "ASK-Conformal")
_T95 = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31, 9: 2.26}


def ci(values: list[float]) -> tuple[float, float]:
    """(mean, half-width of the 95 % t interval); half-width 0 for one value."""
    if not values:
        return float("nan"), float("nan")
    m = statistics.fmean(values)
    if len(values) < 2:
        return m, 0.0
    t = _T95.get(len(values) - 1, 1.96)
    return m, t * statistics.stdev(values) / len(values) ** 0.5


def asks(record) -> int:
    return int(record.intent_stage.asked) + int(record.task_stage.asked)


def run_stats(data: RunData, budget: int) -> dict:
    """Per-run numbers the tables need."""
    by_day: dict[int, list] = defaultdict(list)
    for r in data.records:
        by_day[r.day].append(r)
    days = sorted(by_day)
    rate = {d: data.days[k]["ask_rate"] for k, d in enumerate(days)}
    acc = {d: data.days[k]["task_accuracy"] for k, d in enumerate(days)}
    person = {d: by_day[d][0].person for d in days}
    new_person = [d for k, d in enumerate(days) if k and person[d] != person[days[k - 1]]]
    # a person the robot has not met before (the settings rotate three people, so most
    # "new person" days above bring back someone it has met)
    first_met = [d for k, d in enumerate(days)
                 if k and person[d] not in {person[e] for e in days[:k]}]

    def against_day_before(ds: list[int]) -> list[tuple[float, float]]:
        return [(rate[d], rate[days[days.index(d) - 1]]) for d in ds]

    by_hour: dict[int, int] = defaultdict(int)
    for r in data.records:
        by_hour[r.hour] += asks(r)
    bound = [sum(asks(r) for r in by_day[d]) >= budget > 0 for d in days]
    return {"U": data.summary["utility"], "acc": data.summary["task_accuracy"],
            "ask": data.summary["ask_rate"], "ask0": rate[days[0]], "askN": rate[days[-1]],
            "acc0": acc[days[0]], "accN": acc[days[-1]],
            "new": against_day_before(new_person), "first_met": against_day_before(first_met),
            "by_hour": dict(by_hour), "bound": sum(bound) / max(len(bound), 1)}


def run_all(args, methods, budget: int, out: Path) -> dict:
    specs = plan_protocol(methods, args.settings, args.types, args.seeds, fidelity="none",
                          days=args.days,
                          overrides=[f"episode.ask_budget={budget}", *args.overrides])
    outcomes = run_specs(specs, out, workers=args.workers)
    cells: dict = defaultdict(list)
    for o in outcomes:
        if o.error:
            print(f"FAILED {o.run_dir}: {o.error.splitlines()[0]}", flush=True)
            continue
        s = o.spec
        cells[(s.collaboration, s.setting, s.method)].append(
            run_stats(load_run(RunDir(Path(o.run_dir))), budget))
    return cells


def fmt(values: list[float]) -> str:
    m, h = ci(values)
    return f"{m:.3f}±{h:.3f}"


def report(cells: dict, methods, args) -> list[str]:
    lines = []
    for t in args.types:
        for s in args.settings:
            lines.append(f"\nType {t} / {s}")
            lines.append(f"  {'method':24s} {'U':>13s} {'task acc':>13s} {'ASK':>13s} "
                         f"{'ASK d0':>7s} {'ASK last':>8s} {'new/prev':>11s} {'bound':>6s}")
            for m in methods:
                runs = cells.get((t, s, m), [])
                if not runs:
                    continue
                new = [p for r in runs for p in r["new"]]
                newtxt = (f"{statistics.fmean(a for a, _ in new):.2f}/"
                          f"{statistics.fmean(b for _, b in new):.2f}") if new else "-"
                lines.append(
                    f"  {m:24s} {fmt([r['U'] for r in runs]):>13s} "
                    f"{fmt([r['acc'] for r in runs]):>13s} {fmt([r['ask'] for r in runs]):>13s} "
                    f"{statistics.fmean(r['ask0'] for r in runs):7.3f} "
                    f"{statistics.fmean(r['askN'] for r in runs):8.3f} {newtxt:>11s} "
                    f"{statistics.fmean(r['bound'] for r in runs):6.2f}")
    lines.append("\nasks by hour of day (all cells, seeds summed)")
    for m in methods:
        hours: dict[int, int] = defaultdict(int)
        for (_, _, mm), runs in cells.items():
            if mm == m:
                for r in runs:
                    for h, n in r["by_hour"].items():
                        hours[h] += n
        if hours:
            lines.append(f"  {m:24s} " + " ".join(f"{h}:{hours[h]}" for h in sorted(hours)))
    return lines


def targets(cells: dict, args) -> list[str]:
    out = ["\nTargets"]

    def runs(t, s, m):
        return cells.get((t, s, m), [])

    def line(name: str, met: bool | None, gap: str) -> None:
        state = "n/a (not run)" if met is None else ("met" if met else "MISSED")
        out.append(f"  {name}: {state}; {gap}")

    # adaptation
    for m in ("ASK-RL", "ASK-L2D"):
        for t in args.types:
            rs = runs(t, "same_person_same_scene", m)
            if not rs:
                line(f"adaptation {m} type{t}", None, "")
                continue
            a0, aN = (statistics.fmean(r[k] for r in rs) for k in ("ask0", "askN"))
            c0, cN = (statistics.fmean(r[k] for r in rs) for k in ("acc0", "accN"))
            line(f"adaptation {m} type{t}", aN <= 0.7 * a0 and cN >= c0,
                 f"ASK last {aN:.3f} vs 0.7 x day0 {0.7 * a0:.3f} (gap {aN - 0.7 * a0:+.3f}); "
                 f"acc last {cN:.3f} vs day0 {c0:.3f} (gap {cN - c0:+.3f})")
    # re-asking with a new person
    for m in ("ASK-RL", "ASK-L2D"):
        for s in ("diff_people_same_scene", "diff_people_diff_scenes"):
            for t in args.types:
                new = [p for r in runs(t, s, m) for p in r["new"]]
                if not new:
                    line(f"re-ask {m} type{t} {s}", None, "")
                    continue
                a, b = (statistics.fmean(col) for col in zip(*new, strict=True))
                first = [p for r in runs(t, s, m) for p in r["first_met"]]
                fa, fb = (statistics.fmean(col) for col in zip(*first, strict=True))
                line(f"re-ask {m} type{t} {s}", a > b,
                     f"new-person day {a:.3f} vs day before {b:.3f} (gap {a - b:+.3f}); "
                     f"first meetings only, for reference: {fa:.3f} vs {fb:.3f}")
    # better than passive
    for m in ("ASK-RL", "ASK-L2D"):
        wins, n = 0, 0
        for t in args.types:
            for s in args.settings:
                a, b = runs(t, s, m), runs(t, s, "No-Ask")
                if len(a) >= 2 and len(b) >= 2:  # an interval needs two seeds
                    n += 1
                    (ma, ha), (mb, hb) = ci([r["U"] for r in a]), ci([r["U"] for r in b])
                    wins += (ma - ha) > (mb + hb)
        line(f"better than No-Ask {m}", None if n == 0 else wins >= min(6, n),
             f"{wins}/{n} cells with non-overlapping CIs (need 6 of 8; >= 2 seeds a cell)")
    # ceiling
    worst = None
    for t in args.types:
        for s in args.settings:
            a, b = runs(t, s, "ASK-RL"), runs(t, s, "Oracle-Ask")
            if a and b:
                ratio = ci([r["U"] for r in a])[0] / max(ci([r["U"] for r in b])[0], 1e-9)
                worst = ratio if worst is None else min(worst, ratio)
    line("ASK-RL >= 0.85 x Oracle-Ask U", None if worst is None else worst >= 0.85,
         "" if worst is None else f"worst cell ratio {worst:.3f} (gap {worst - 0.85:+.3f})")
    # methods differ
    rates = {m: statistics.fmean(r["ask"] for (_, _, mm), rs in cells.items() if mm == m
                                 for r in rs)
             for m in LEARNED if any(mm == m for (_, _, mm) in cells)}
    if len(rates) >= 2:
        spread = max(rates.values()) - min(rates.values())
        line("learned methods' ASK rates differ", spread > 0.05,
             ", ".join(f"{m} {v:.3f}" for m, v in rates.items()) + f" (spread {spread:.3f})")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--methods", nargs="+", default=list(METHODS))
    ap.add_argument("--types", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--settings", nargs="+", default=list(SETTING_NAMES))
    ap.add_argument("--days", type=int, default=None, help="days per episode (the setting's)")
    ap.add_argument("--budget", type=int, default=None, help="ask_budget (scenario default)")
    ap.add_argument("--budgets", type=int, nargs="*", default=None,
                    help="run the ask_budget sweep for the learned methods instead")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("/tmp/ask_learning"))
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario override for every run, e.g. human.habits=0.5 (repeatable)")
    args = ap.parse_args()
    if args.out.exists():
        shutil.rmtree(args.out)
    if args.budgets:
        methods = [m for m in args.methods if m in LEARNED] or list(LEARNED)
        print(f"ask_budget sweep, seeds {args.seeds}, types {args.types}, "
              f"settings {args.settings}")
        for b in args.budgets:
            cells = run_all(args, methods, b, args.out / f"budget{b}")
            for m in methods:
                rs = [r for (_, _, mm), v in cells.items() if mm == m for r in v]
                if rs:
                    print(f"  budget {b:3d} {m:14s} U {fmt([r['U'] for r in rs])} "
                          f"ASK {fmt([r['ask'] for r in rs])} budget-bound days "
                          f"{statistics.fmean(r['bound'] for r in rs):.2f}", flush=True)
        return 0
    from pact_drake.scenario import load_scenario

    budget = args.budget if args.budget is not None else load_scenario("default").episode.ask_budget
    print(f"methods {args.methods}, seeds {args.seeds}, types {args.types}, budget {budget}")
    cells = run_all(args, args.methods, budget, args.out)
    print("\n".join(report(cells, args.methods, args) + targets(cells, args)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
