"""The physics step size against measured accuracy (issue #20, "simulation at a higher
real-time factor": check the step rate against the accuracy).

    python -m benchmarks.physics_step [--steps 0.005 0.01 0.02 0.03] [--rest-s 3]
                                      [--set station.base_kp=16000 ...]

For each MultibodyPlant time step it runs the goals of the execution regression
table (``tests/test_execution_regression.TABLE``: 13 pick-and-place goals in three
scenes, the table's seed) under physics, and measures along every step of the
simulation what a larger step could spoil:

* success, and the distance of each object's final position from where the same goal
  leaves it at kinematic fidelity (the table's test allows 5 cm);
* PD tracking: the largest |q - q_desired| of the arm and torso joints (rad or m) and
  of the base position (m) while a trajectory runs (the executor calls a segment end
  more than 5 cm off a collision);
* the largest lateral velocity of the base in its own frame while a drive is commanded
  (the differential-drive test allows 1 cm/s);
* resting objects with sleep off (every object awake, the robot and the person still):
  the largest drift over ``--rest-s`` seconds.

It prints one row per step, with the simulation's wall time per simulated second.
``--set`` overrides the scenario of the physics runs (gains, contact settings).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

_ROOT = Path(__file__).resolve().parent.parent
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))  # the regression table lives in tests/

from pact_drake.planners.diff_drive import body_velocity  # noqa: E402

from pact_drake.scenario import load_scenario  # noqa: E402
from pact_drake.sim.execution import AssistanceExecutor, build_assistance_station  # noqa: E402
from pact_drake.world import Assistance, Goal  # noqa: E402
from tests.test_execution_regression import SEED, TABLE  # noqa: E402


class TrackingMonitor:
    """A Simulator monitor: the worst tracking error, and lateral base speed in drives."""

    def __init__(self, station) -> None:
        self.station = station
        spec = station.fetch_spec
        self.arm = np.asarray(spec.indices("torso") + spec.indices("arm"), int)
        self.base = np.asarray(spec.indices("base"), int)  # x, y, yaw
        self.arm_err = 0.0
        self.base_err = 0.0
        self.lateral = 0.0

    def __call__(self, _context):
        from pydrake.systems.framework import EventStatus

        st = self.station
        q, v = st.fetch_positions(), st.fetch_velocities()
        q_d, v_d = st.command_source.desired(st.context)
        self.arm_err = max(self.arm_err, float(np.max(np.abs(q[self.arm] - q_d[self.arm]))))
        self.base_err = max(self.base_err, float(np.hypot(*(q[self.base[:2]]
                                                             - q_d[self.base[:2]]))))
        if np.any(np.abs(v_d[self.base]) > 1e-9):  # a base drive is commanded
            _, lat = body_velocity(q[self.base[2]], v[self.base[0]], v[self.base[1]])
            self.lateral = max(self.lateral, abs(float(lat)))
        return EventStatus.Succeeded()


def run_table(time_step: float | None, fidelity: str, progress,
              extra: tuple[str, ...] = ()) -> dict:
    """Every table goal at ``fidelity``; final positions per goal, tracking, wall times.
    ``extra``: scenario overrides (``key=value``) applied after the step's."""
    finals, successes = {}, {}
    arm_err = base_err = lateral = 0.0
    sim_wall = sim_s = 0.0
    for scene, goals in TABLE.items():
        overrides = [f"station.scene={scene}"]
        if time_step is not None:
            overrides.append(f"station.time_step={time_step}")
        overrides.extend(extra)
        scenario = load_scenario("default", overrides)
        station = build_assistance_station(scenario)
        executor = AssistanceExecutor(station, scenario.planning, SEED, fidelity)
        monitor = TrackingMonitor(station)
        if fidelity == "physics":
            station.simulator.set_monitor(monitor)
        timed = _time_advances(station)
        t0 = station.context.get_time()
        outcome = executor.execute(Assistance(tuple(Goal("pick_place", o, r) for o, r in goals)))
        station.simulator.clear_monitor()
        sim_wall += timed[0]
        sim_s += station.context.get_time() - t0
        for g in outcome.goals:
            key = (scene, g.goal.object_id, g.goal.receptacle)
            finals[key] = np.asarray(g.final_position, float)
            successes[key] = bool(g.success)
        arm_err, base_err = max(arm_err, monitor.arm_err), max(base_err, monitor.base_err)
        lateral = max(lateral, monitor.lateral)
        progress.update(1)
    return dict(finals=finals, successes=successes, arm_err=arm_err, base_err=base_err,
                lateral=lateral, sim_wall=sim_wall, sim_s=sim_s)


def _time_advances(station) -> list[float]:
    """Wrap ``station.advance_to`` to add up its wall time into the returned cell."""
    cell = [0.0]
    inner = station.advance_to

    def timed(t: float) -> None:
        start = time.perf_counter()
        inner(t)
        cell[0] += time.perf_counter() - start

    station.advance_to = timed
    return cell


def resting_drift(time_step: float, seconds: float, extra: tuple[str, ...] = ()) -> float:
    """Largest object drift (m) over ``seconds`` with every object awake (sleep off)."""
    scenario = load_scenario("default", [f"station.time_step={time_step}",
                                         "station.sleep_resting_objects=false", *extra])
    station = build_assistance_station(scenario)
    station.advance(0.5)  # the first contacts form
    before = {oid: station.object_pose(oid).translation().copy() for oid in station.object_ids()}
    station.advance(seconds)
    return max(float(np.linalg.norm(station.object_pose(oid).translation() - p))
               for oid, p in before.items())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=float, nargs="+", default=[0.005, 0.01, 0.02, 0.03])
    parser.add_argument("--rest-s", type=float, default=3.0)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="a scenario override for the physics runs (repeatable), "
                             "e.g. station.base_kp=20000")
    args = parser.parse_args()
    with tqdm(total=len(TABLE) * (len(args.steps) + 1), desc="table runs") as progress:
        reference = run_table(None, "kinematic", progress)
        rows = []
        for dt in args.steps:
            result = run_table(dt, "physics", progress, tuple(args.overrides))
            drift = resting_drift(dt, args.rest_s, tuple(args.overrides))
            offsets = [float(np.linalg.norm(result["finals"][k] - reference["finals"][k]))
                       for k, ok in result["successes"].items() if ok and reference["successes"][k]]
            rows.append((dt, result, offsets, drift))
    n = len(reference["successes"])
    print(f"\n{n} regression-table goals in {len(TABLE)} scenes, seed {SEED}; "
          f"kinematic reference: {sum(reference['successes'].values())}/{n} succeed")
    header = (f"{'step (s)':>9} {'success':>8} {'final vs kinematic (mm) median/max':>36} "
              f"{'arm err (mrad|mm)':>18} {'base err (mm)':>14} {'lateral (mm/s)':>15} "
              f"{'rest drift (mm)':>16} {'sim wall / sim s':>17}")
    print(header)
    for dt, result, offsets, drift in rows:
        ok = sum(result["successes"].values())
        med = 1000 * float(np.median(offsets)) if offsets else float("nan")
        worst = 1000 * max(offsets) if offsets else float("nan")
        per_s = result["sim_wall"] / max(result["sim_s"], 1e-9)
        print(f"{dt:9.3f} {ok:>5}/{n:<2} {med:>24.1f} / {worst:<9.1f} "
              f"{1000 * result['arm_err']:>18.1f} {1000 * result['base_err']:>14.1f} "
              f"{1000 * result['lateral']:>15.2f} {1000 * drift:>16.2f} {per_s:>17.3f}")
    print("(sim wall / sim s: wall seconds of Station.advance_to per simulated second, the "
          "planning excluded; arm err mixes the arm joints in mrad and the torso in mm)")


if __name__ == "__main__":
    main()
