"""How much can a robot learn of the person's needs from history? Ceilings on passive A_t.

Whether asking less pays off over days depends on how predictable the person
is (issue 15). This reads the recorded needs of protocol runs (any method: the
people and needs of one seed are the same for all methods) and prints, per
collaboration type and setting:

* ``routine intent``: how often the true intent equals the person's true intent
  at the same hour on their previous day (a robot that only replays that day);
* ``history ceiling``: the passive A_t of a robot that is *told the true intent*
  and predicts the remaining tasks as the most frequent task classes among the
  same person's earlier steps of that intent, the observed first task's class
  left out (as many as remain). Classes follow the judge: object kind, or the
  category where the vocabulary makes it substitutable; receptacle kind and
  room (Type 1) or kind (Type 2);
* ``hindsight ceiling``: the same, counting every step of the episode (today's
  included): what a robot could reach with unlimited history of this person.

Both ceilings read the latent need: they are diagnostics, never robot inputs.
A robot's passive task accuracy stays below them; where they are low, the
task-level ask stays needed and a rational policy keeps spending its budget.

    .venv/bin/python benchmarks/task_predictability.py [--seeds 0 1 2] [--out DIR]
        [--set human.habits=0.5]   (a person with habits: human/habits.py)
    .venv/bin/python benchmarks/task_predictability.py --records RUN/records.jsonl ...
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import sys
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
_HERE = Path(__file__).resolve().parent  # benchmarks/logging.py would shadow the stdlib's
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))

from pact_drake.human.vocabulary import load_vocabulary  # noqa: E402

from pact_drake.catalog import load_scene  # noqa: E402
from pact_drake.run.protocol import SETTING_NAMES, plan_protocol  # noqa: E402
from pact_drake.run.report import load_run  # noqa: E402
from pact_drake.run.run_dir import RunDir  # noqa: E402
from pact_drake.run.sweep import run_specs  # noqa: E402
from pact_drake.world import CollaborationType, StepRecord, Task  # noqa: E402


def task_class(task: Task, collaboration: int, scene: str, substitutable: frozenset[str]
               ) -> tuple[str, str, str]:
    """The judge's equivalence class of a task (see the module docstring)."""
    rec = load_scene(scene).receptacle(task.receptacle)
    obj = task.object_category if task.object_category in substitutable else task.object_kind
    room = rec.room if collaboration == int(CollaborationType.PICK_PLACE) else ""
    return obj, rec.kind, room


def ceilings(records: list[StepRecord], substitutable: frozenset[str]) -> dict[str, float]:
    """Routine intent accuracy and the two passive A_t ceilings of one episode."""
    steps = []
    for r in records:
        classes = [task_class(t, r.collaboration, r.scene, substitutable) for t in r.need.tasks]
        steps.append((r.person, r.day, r.hour, r.need.intent.id, classes))
    by_slot = {(p, d, h): i for p, d, h, i, _ in steps}
    days: dict[str, list[int]] = defaultdict(list)
    for p, d, _, _, _ in steps:
        if d not in days[p]:
            days[p].append(d)
    previous = {(p, d): max((e for e in ds if e < d), default=None)
                for p, ds in days.items() for d in ds}
    routine = [by_slot.get((p, previous[(p, d)], h)) == i for p, d, h, i, _ in steps
               if previous[(p, d)] is not None]

    def predicted(pool, first, n) -> list:
        counts = Counter(c for cs in pool for c in cs)
        counts.pop(first, None)
        return sorted(c for c, _ in counts.most_common(n))

    history, hindsight = [], []
    for p, d, h, intent, classes in steps:
        if previous[(p, d)] is None:  # the person's first day: no history of them yet
            continue
        same = [(dd, hh, cs) for pp, dd, hh, ii, cs in steps if pp == p and ii == intent]
        remaining = sorted(classes[1:])
        earlier = [cs for dd, hh, cs in same if (dd, hh) < (d, h)]
        history.append(predicted(earlier, classes[0], len(remaining)) == remaining)
        hindsight.append(predicted([cs for _, _, cs in same], classes[0],
                                   len(remaining)) == remaining)
    mean = statistics.fmean
    return {"routine": mean(routine) if routine else float("nan"),
            "history": mean(history) if history else float("nan"),
            "hindsight": mean(hindsight) if hindsight else float("nan")}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=Path, nargs="*", default=None,
                    help="run directories (or their records.jsonl) to read instead of running")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--types", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--settings", nargs="+", default=list(SETTING_NAMES))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("/tmp/task_predictability"))
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario override for every run, e.g. human.habits=0.5 (repeatable)")
    args = ap.parse_args()
    if args.records:
        runs = [p.parent if p.name == "records.jsonl" else p for p in args.records]
    else:
        if args.out.exists():
            shutil.rmtree(args.out)
        specs = plan_protocol(["No-Ask"], args.settings, args.types, args.seeds, fidelity="none",
                              overrides=args.overrides)
        runs = [Path(o.run_dir) for o in run_specs(specs, args.out, workers=args.workers)
                if not o.error]
    substitutable = frozenset(load_vocabulary().substitutable_categories)
    cells: dict = defaultdict(list)
    for run in runs:
        data = load_run(RunDir(run))
        cells[(data.collaboration, data.setting)].append(
            ceilings(data.records, substitutable))
    print(f"{'type':>4s} {'setting':26s} {'runs':>4s} {'routine intent':>15s} "
          f"{'history ceiling':>16s} {'hindsight ceiling':>18s}")
    for (t, s), rows in sorted(cells.items()):
        print(f"{t:4d} {s:26s} {len(rows):4d} "
              + " ".join(f"{statistics.fmean(r[k] for r in rows):{w}.3f}"
                         for k, w in (("routine", 15), ("history", 16), ("hindsight", 18))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
