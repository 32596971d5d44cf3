"""Wall time of the whole PACT protocol for one embedded method.

1. fidelity ``none``: both types x four settings = 672 steps (target < 2 min);
2. fidelity ``kinematic``: a subset (``--kinematic-steps`` steps of one Type 1
   and one Type 2 episode), extrapolated to 672 steps (printed as such);
3. fidelity ``physics``: one day (``--physics-steps``, default 12 = one full
   day) of a Type 1 episode.

Then the report over the ``none`` sweep. Usage::

    .venv/bin/python benchmarks/protocol.py [--method ASK-RL] [--out /tmp/pact_bench]
        [--skip-kinematic] [--skip-physics] [--workers 1]
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
# benchmarks/ holds a logging.py that would shadow the standard library's.
_HERE = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != _HERE]
sys.path.insert(0, str(_HERE.parent))

from pact_drake.run.episode import run_episode  # noqa: E402
from pact_drake.run.protocol import plan_protocol, protocol_steps  # noqa: E402
from pact_drake.run.report import make_report  # noqa: E402
from pact_drake.run.sweep import run_specs  # noqa: E402


def _episode(out: Path, method: str, fidelity: str, collaboration: int, steps: int,
             setting: str = "same_person_same_scene") -> tuple[float, int, dict]:
    (spec,) = plan_protocol([method], [setting], [collaboration], [0], days=1,
                            steps_per_day=steps, fidelity=fidelity)
    t0 = time.perf_counter()
    result = run_episode(spec.load(), out / spec.run_name, progress=True, resume=False)
    return time.perf_counter() - t0, len(result.records), result.summary


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="ASK-RL")
    ap.add_argument("--out", type=Path, default=Path("/tmp/pact_bench"))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--kinematic-steps", type=int, default=4)
    ap.add_argument("--physics-steps", type=int, default=12)
    ap.add_argument("--none-days", type=int, default=None,
                    help="days per none-fidelity episode (default: the protocol's; fewer days "
                         "are extrapolated to the 672 steps)")
    ap.add_argument("--skip-none", action="store_true")
    ap.add_argument("--skip-kinematic", action="store_true")
    ap.add_argument("--skip-physics", action="store_true")
    args = ap.parse_args()
    if args.out.exists():
        shutil.rmtree(args.out)
    args.out.mkdir(parents=True)
    lines = []

    if not args.skip_none:
        full = protocol_steps(plan_protocol([args.method], fidelity="none"))
        specs = plan_protocol([args.method], fidelity="none", days=args.none_days)
        n = protocol_steps(specs)
        t0 = time.perf_counter()
        outcomes = run_specs(specs, args.out / "none", workers=args.workers)
        wall = time.perf_counter() - t0
        failed = [o for o in outcomes if o.error]
        steps = sum(o.steps for o in outcomes)
        est = wall / max(steps, 1) * full
        lines.append(f"none fidelity: {len(specs)} episodes, {steps}/{n} steps in {wall:.1f} s "
                     f"({wall / max(steps, 1) * 1000:.0f} ms/step, workers={args.workers})"
                     + ("" if n == full else f"; extrapolated to {full} steps: {est:.0f} s")
                     + f"; target < 120 s: {'met' if est < 120 else 'NOT met'}"
                     + (f"; issue #20's <= 60 s with 2 workers: "
                        f"{'met' if est <= 60 else f'missed by {est - 60:.0f} s'}"
                        if args.workers == 2 else ""))
        for o in failed:
            lines.append(f"  FAILED {o.run_dir}: {o.error.splitlines()[0]}")
        for o in outcomes:
            if o.summary:
                s = o.summary
                lines.append(f"  type{o.spec.collaboration} {o.spec.setting:26s} "
                             f"intentF1 {s['intent_f1']:.3f} taskF1 {s['task_f1']:.3f} "
                             f"taskAcc {s['task_accuracy']:.3f} ASK {s['ask_rate']:.3f} "
                             f"U {s['utility']:.3f} ({o.wall_time_s:.1f} s)")
        if len(failed) < len(outcomes):
            files = make_report(args.out / "none", args.out / "report")
            lines.append(f"  report: {len(files)} files in {args.out / 'report'}")
        print("\n".join(lines), flush=True)

    if not args.skip_kinematic:
        total_wall, total_steps = 0.0, 0
        for t in (1, 2):
            wall, steps, s = _episode(args.out / "kinematic", args.method, "kinematic", t,
                                      args.kinematic_steps)
            total_wall += wall
            total_steps += steps
            line = (f"kinematic type{t}: {steps} steps in {wall:.1f} s "
                    f"({wall / max(steps, 1):.1f} s/step incl. station build); "
                    f"physical success {s['physical_success']:.3f}, steps with errors "
                    f"{s['steps_with_errors']}")
            lines.append(line)
            print(line, flush=True)
        per_step = total_wall / max(total_steps, 1)
        line = (f"kinematic: {per_step:.1f} s/step -> 672 steps extrapolated "
                f"{per_step * 672 / 60:.1f} min (serial; subset of {total_steps} steps)")
        lines.append(line)
        print(line, flush=True)

    if not args.skip_physics:
        wall, steps, s = _episode(args.out / "physics", args.method, "physics", 1,
                                  args.physics_steps)
        line = (f"physics type1: {steps} steps in {wall:.1f} s ({wall / max(steps, 1):.1f} "
                f"s/step); one 12-step day ~ {wall / max(steps, 1) * 12 / 60:.1f} min; "
                f"physical success {s['physical_success']:.3f}, steps with errors "
                f"{s['steps_with_errors']}")
        lines.append(line)
        print(line, flush=True)

    print("\n=== summary ===\n" + "\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
