"""The episode's logger: MCAP for Foxglove, Meshcat (live, recordings, plans).

:class:`EpisodeLogger` is what :func:`pact_drake.run.episode.run_episode` calls
(``logger=``): ``station_kwargs()`` when it builds a station (the Meshcat and a
``before_build`` hook adding :class:`~pact_drake.logs.mcap_system.McapStreamSystem`),
``on_station(station)`` once built, then per step ``on_step_start``,
``on_event(topic, payload)`` as the step's phases happen, ``on_plan`` for each
trajectory (the station's ``trajectory_listeners`` call it for every commanded
trajectory), ``on_step_end(record)`` and finally ``close()``.

Written into the run directory:

* ``episode.mcap``: metadata (seed, package versions, the resolved scenario), ``/scene``,
  ``/tf``, ``/tf_static``, ``/joint_states``, ``/person/joint_states``, ``/plan/*`` and
  the ``/pact/*`` JSON events (see :class:`pact_drake.logs.mcap_log.Topics`), all stamped with
  simulated time; flushed (chunk closed) after every step.
* ``meshcat/step_0003.html`` or ``meshcat/day_00.html``: standalone Meshcat recordings
  (``record="step"`` or ``"day"``) with the step's plans drawn.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pact_drake.logs.mcap_log import (
    McapConfig,
    McapLog,
    SimClock,
    Topics,
    camera_calibration,
    compressed_image,
    frame_transforms,
    line_entity,
    package_versions,
    scene_update,
    triad_entity,
)
from pact_drake.world import StepRecord, to_jsonable

RECORD_MODES = ("none", "step", "day")
MCAP_FILE = "episode.mcap"

# Short event names accepted by on_event, and their topics.
EVENT_TOPICS = {
    "need": Topics.NEED, "observation": Topics.OBSERVATION,
    "intent_stage": Topics.INTENT_STAGE, "task_stage": Topics.TASK_STAGE,
    "question": Topics.QUESTION, "answer": Topics.ANSWER, "assistance": Topics.ASSISTANCE,
    "outcome": Topics.OUTCOME, "feedback": Topics.FEEDBACK, "error": Topics.ERROR,
    "step": Topics.STEP,
}


@dataclass
class LoggingConfig:
    """What the episode logs.

    Attributes:
        mcap: write ``episode.mcap`` into the run directory.
        mcap_config: rates, chunking and clock of the MCAP log.
        meshcat: show the episode live in Meshcat (prints its URL).
        record: ``none``, ``step`` or ``day``: standalone Meshcat HTML per step / per day
            (under ``<run dir>/meshcat``). Starts Meshcat (not necessarily live).
        draw_plans: draw each trajectory's end-effector trace, base path and frames in
            Meshcat (when Meshcat is on).
        recording_fps: frames per second of the recordings (at most the station's
            Meshcat publish rate; lower keeps day-long recordings small).
    """

    mcap: bool = True
    mcap_config: McapConfig = field(default_factory=McapConfig)
    meshcat: bool = False
    record: str = "none"
    draw_plans: bool = True
    recording_fps: float = 12.5

    def __post_init__(self) -> None:
        if self.record not in RECORD_MODES:
            raise ValueError(f"LoggingConfig.record '{self.record}' is not one of {RECORD_MODES}")

    @property
    def uses_meshcat(self) -> bool:
        return self.meshcat or self.record != "none"


def _timed(method):
    """Add the wall time of an outermost logger call to ``self._busy_s``."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        if self._timing_depth:
            return method(self, *args, **kwargs)
        self._timing_depth += 1
        started = time.perf_counter()
        try:
            return method(self, *args, **kwargs)
        finally:
            self._timing_depth -= 1
            self._busy_s += time.perf_counter() - started

    return wrapper


def _step_header(index: int, day: int, hour: int) -> dict[str, int]:
    return {"step": int(index), "day": int(day), "hour": int(hour)}


class EpisodeLogger:
    """Logs one episode into its run directory (see the module docstring)."""

    def __init__(self, run_dir: str | Path, config: LoggingConfig | None = None, *,
                 scenario: Any = None, meshcat: Any = None) -> None:
        self._busy_s = 0.0
        self._timing_depth = 0
        self.run_dir = Path(run_dir)
        self.config = config or LoggingConfig()
        mc = self.config.mcap_config
        self.clock = SimClock(mc.epoch_ns)
        self.log: McapLog | None = None
        if self.config.mcap:
            from pact_drake.logs.event_schemas import schema_for

            self.log = McapLog(self._free_mcap_path(), mc, json_schemas=schema_for)
            self._write_metadata(scenario)
        self.meshcat = meshcat
        if self.meshcat is None and self.config.uses_meshcat:
            from pydrake.geometry import Meshcat

            self.meshcat = Meshcat()
        if self.meshcat is not None and self.config.meshcat:
            print(f"Meshcat: {self.meshcat.web_url()}", flush=True)
        self.station = None
        self.system = None
        self._tracer = None
        self._step: dict[str, int] | None = None
        self._written: set[str] = set()
        self._plans_in_step = 0
        self._recording: str | None = None  # label of the recording in progress
        self.recordings: list[Path] = []
        self._totals = {"steps": 0, "A": 0.0, "questions": 0, "asking_steps": 0}
        self.closed = False

    @property
    def busy_s(self) -> float:
        """Wall time spent logging so far (hooks and the streaming system)."""
        return self._busy_s + (self.system.busy_s if self.system is not None else 0.0)

    # --- files ------------------------------------------------------------
    def _free_mcap_path(self) -> Path:
        """``episode.mcap``, or ``episode_1.mcap``... when resuming into the same run dir."""
        path = self.run_dir / MCAP_FILE
        n = 1
        while path.exists():
            path = self.run_dir / f"episode_{n}.mcap"
            n += 1
        return path

    @property
    def mcap_path(self) -> Path | None:
        return self.log.path if self.log is not None else None

    @property
    def recordings_dir(self) -> Path:
        return self.run_dir / "meshcat"

    def _write_metadata(self, scenario: Any) -> None:
        versions = package_versions()
        self.log.add_metadata("versions", versions)
        if scenario is not None:
            from pact_drake.scenario import scenario_to_dict

            self.log.add_metadata("run", {
                "seed": str(int(scenario.random_seed)), "scenario_name": scenario.name,
                "run_dir": str(self.run_dir)})
            self.log.add_metadata("scenario", {"scenario": scenario_to_dict(scenario)})
        self.log.flush()

    # --- the station ------------------------------------------------------
    def station_kwargs(self) -> dict[str, Any]:
        """Keyword arguments for :func:`pact_drake.sim.station.build_station`."""
        kwargs: dict[str, Any] = {}
        if self.meshcat is not None:
            kwargs["meshcat"] = self.meshcat
        if self.log is not None:
            kwargs["before_build"] = self._add_system
        return kwargs

    def _add_system(self, builder, plant, animator, handles) -> None:
        from pact_drake.fetch import load_fetch_spec
        from pact_drake.logs.mcap_system import add_mcap_system

        self.system = add_mcap_system(builder, plant, handles.fetch,
                                      load_fetch_spec().joint_names, self.clock,
                                      self.config.mcap_config, animator=animator, log=self.log)

    @_timed
    def on_station(self, station) -> None:
        """A station was built (or rebuilt for another scene): log its geometry, listen to
        its trajectories."""
        from pact_drake.logs.meshcat_plans import PlanTracer

        self.station = station
        base = tuple(station.fetch_indices("base"))
        self._tracer = PlanTracer(station.plant, station.fetch, base_indices=base)
        if self._on_trajectory not in station.trajectory_listeners:
            station.trajectory_listeners.append(self._on_trajectory)
        if self.meshcat is not None and hasattr(station, "catalog"):
            from pact_drake.logs.recording import frame_camera

            frame_camera(self.meshcat, station.catalog)
        # Its geometry goes to /scene at the next on_step_start (stamped with that step).

    def _station_time(self) -> float | None:
        return float(self.station.time) if self.station is not None else None

    def _now_ns(self) -> int:
        t = self._station_time()
        return self.clock.ns(t if t is not None else self.clock.station_t0)

    def _write_scene(self) -> None:
        if self.log is None or self.station is None:
            return
        from pact_drake.logs.mcap_system import scene_entities

        st = self.station
        t_ns = self._now_ns()
        entities = scene_entities(st.plant, st.scene_graph, t_ns,
                                  st.animator.geometry_frames if self.config.mcap_config.log_person
                                  else None)
        self.log.write_proto(Topics.SCENE, scene_update(entities), t_ns)
        if self.system is not None:
            self.system.write(self.system.GetMyContextFromRoot(st.context), static=True)

    # --- steps ------------------------------------------------------------
    @_timed
    def on_step_start(self, index: int, day: int, hour: int) -> None:
        """Anchor the clock at (day, hour), start the step's (or day's) recording."""
        t = self._station_time()
        self.clock.start_step(day, hour, t if t is not None else 0.0)
        self._step = _step_header(index, day, hour)
        self._written = set()
        self._plans_in_step = 0
        if self.system is not None:
            self.system.active = True
        if self.log is not None:
            self.log.write_json(Topics.STEP, {**self._step, "event": "start"}, self._now_ns())
        self._write_scene()
        label = None
        if self.config.record == "step":
            label = f"step_{index:04d}"
        elif self.config.record == "day":
            label = f"day_{day:02d}"
        if label is not None and label != self._recording:
            self._stop_recording()
            self._start_recording(label)
        if self.meshcat is not None:
            from pact_drake.logs.meshcat_plans import clear_plans

            clear_plans(self.meshcat)

    @_timed
    def on_event(self, topic: str, payload: Any) -> None:
        """Log one of the step's events now (``topic``: a short name or a full topic).

        The latent need is flagged ``"ground_truth": true``.
        """
        topic = EVENT_TOPICS.get(topic, topic)
        self._written.add(topic)
        if self.log is None:
            return
        body = {**(self._step or {}), "data": to_jsonable(payload)}
        if topic == Topics.NEED:
            body["ground_truth"] = True
        self.log.write_json(topic, body, self._now_ns())

    @_timed
    def on_camera_frames(self, frames, camera) -> None:
        """Head camera keyframes of the first task: ``(station time, PNG bytes, R_WC,
        p_WC)`` each; ``camera`` has ``width``, ``height`` and ``intrinsics()``.

        MCAP: ``/camera/head/image`` (foxglove.CompressedImage) with
        ``/camera/head/calibration`` and the optical frame ``head_camera`` on ``/tf``;
        Meshcat: the camera's frustum (in the recording at the frame's time).
        """
        from pydrake.math import RotationMatrix

        K = camera.intrinsics()
        for t, png, R_WC, p_WC in frames:
            if self.log is not None:
                ns = self.clock.ns(t)
                q = RotationMatrix(R_WC).ToQuaternion()
                pose = (tuple(p_WC), (q.w(), q.x(), q.y(), q.z()))
                self.log.write_proto(Topics.TF, frame_transforms({"head_camera": pose}, ns),
                                     ns)
                self.log.write_proto(Topics.CAMERA_CALIBRATION, camera_calibration(
                    K, camera.width, camera.height, "head_camera", ns), ns)
                self.log.write_proto(Topics.CAMERA_IMAGE,
                                     compressed_image(png, "head_camera", ns), ns)
            if self.meshcat is not None:
                from pact_drake.logs.meshcat_plans import draw_camera_frustum

                draw_camera_frustum(self.meshcat, R_WC, p_WC, K, camera.width, camera.height,
                                    time_in_recording=t if self._recording else None)

    def _on_trajectory(self, trajectory, start_time: float) -> None:
        step = self._step["step"] if self._step else 0
        self.on_plan(f"step{step:04d}_traj{self._plans_in_step:02d}", trajectory,
                     start_time=start_time)

    @_timed
    def on_plan(self, name: str, trajectory, *, start_time: float | None = None,
                path=None, frames: dict | None = None, kind: str = "fetch") -> None:
        """Log a timed Fetch trajectory (rows = the Fetch's q): its grasp-frame trace, base
        path and frames on ``/plan/*``, its knot points as JSON; draw it in Meshcat.

        ``path``: the planner's geometric waypoints (optional); ``frames``: named
        RigidTransforms (goal, grasp, place poses) to draw as triads.
        """
        self._plans_in_step += 1
        if self._tracer is None:
            return
        from pact_drake.logs.mcap_system import pose_of
        from pact_drake.logs.meshcat_plans import draw_plan

        mc = self.config.mcap_config
        trace = self._tracer.trace(name, trajectory, mc.plan_sample_s, frames)
        if self.log is not None:
            t0 = self._station_time() if start_time is None else start_time
            t_ns = self.clock.ns(t0) if t0 is not None else self._now_ns()
            meta = {"plan": name, "kind": kind,
                    **{k: str(v) for k, v in (self._step or {}).items()}}
            ee = line_entity(f"plan/{name}/ee", trace.ee_points, (0.9, 0.3, 0.1, 1), t_ns,
                             metadata=meta)
            self.log.write_proto(Topics.PLAN_EE, scene_update([ee]), t_ns)
            if trace.moves_base():
                pts = [(x, y, 0.02) for x, y, _ in trace.base]
                base = line_entity(f"plan/{name}/base", pts, (0.1, 0.4, 0.9, 1), t_ns,
                                   thickness=0.02, metadata=meta)
                self.log.write_proto(Topics.PLAN_BASE, scene_update([base]), t_ns)
            triads = [triad_entity(f"plan/{name}/start", pose_of(trace.X_WG[0]), t_ns),
                      triad_entity(f"plan/{name}/end", pose_of(trace.X_WG[-1]), t_ns)]
            triads += [triad_entity(f"plan/{name}/{k}", pose_of(X), t_ns)
                       for k, X in trace.frames.items()]
            self.log.write_proto(Topics.PLAN_FRAMES, scene_update(triads), t_ns)
            self.log.write_json(Topics.PLAN_KNOTS, {
                **(self._step or {}), "plan": name, "kind": kind,
                "start_time_s": t0, "duration_s": trace.duration,
                "joint_names": list(self.station.fetch_joint_names),
                "knots": _knots(trajectory),
                "path": None if path is None else [list(map(float, row)) for row in path],
                "ee_start": list(trace.ee_points[0]), "ee_end": list(trace.ee_points[-1]),
            }, t_ns)
        if self.meshcat is not None and self.config.draw_plans:
            draw_plan(self.meshcat, trace)

    @_timed
    def on_step_end(self, record: StepRecord) -> None:
        """Log the record's events not yet logged, the step's end; flush the MCAP chunk."""
        if self._step is None:
            self._step = _step_header(record.step, record.day, record.hour)
        if self.log is not None:
            events = {
                Topics.NEED: record.need, Topics.OBSERVATION: record.observation,
                Topics.INTENT_STAGE: record.intent_stage, Topics.TASK_STAGE: record.task_stage,
                Topics.ASSISTANCE: record.assistance, Topics.OUTCOME: record.outcome,
                Topics.FEEDBACK: record.feedback,
            }
            for topic, payload in events.items():
                if topic not in self._written:
                    self.on_event(topic, payload)
            if Topics.QUESTION not in self._written:
                for stage in (record.intent_stage, record.task_stage):
                    if stage.asked and stage.question is not None:
                        self.on_event(Topics.QUESTION, stage.question)
                        self.on_event(Topics.ANSWER, stage.answer)
            for error in record.errors:
                self.on_event(Topics.ERROR, {"error": error})
            self.log.write_json(Topics.STEP, {
                **self._step, "event": "end", "budget_left": record.budget_left,
                "timings": record.timings, "errors": list(record.errors),
                "assistance_score": record.feedback.assistance_score,
                "physical_success": record.outcome.success_rate,
                "questions_asked": record.questions_asked,
                **self._running_metrics(record)}, self._now_ns())
            self.log.flush()
        if self.config.record == "step":
            self._stop_recording()
        self._step = None

    def _running_metrics(self, record: StepRecord) -> dict[str, float | int]:
        """Per-step ASK flags and U = sum A_t / (T + K), ASK rate over this file's steps
        so far (docs/metrics.md; a resumed run's file starts its own sums)."""
        totals = self._totals
        intent, task = int(record.intent_stage.asked), int(record.task_stage.asked)
        totals["steps"] += 1
        totals["A"] += float(record.feedback.assistance_score)
        totals["questions"] += int(record.questions_asked)
        totals["asking_steps"] += int(intent or task)
        T = totals["steps"]
        return {"intent_asked": intent, "task_asked": task, "ask": int(intent or task),
                "logged_steps": T, "utility": totals["A"] / (T + totals["questions"]),
                "ask_rate": totals["asking_steps"] / T}

    # --- Meshcat recordings -------------------------------------------------
    def _start_recording(self, label: str) -> None:
        if self.meshcat is None or self.station is None:
            return  # fidelity none: nothing to record
        period = self.station.config.publish_period if self.station is not None else 0.04
        fps = min(1.0 / period, self.config.recording_fps)
        self.meshcat.StartRecording(frames_per_second=fps,
                                    set_visualizations_while_recording=self.config.meshcat)
        t = self._station_time()
        self.meshcat.get_mutable_recording().set_start_time(t if t is not None else 0.0)
        self._recording = label

    def _stop_recording(self) -> None:
        if self.meshcat is None or self._recording is None:
            return
        from pact_drake.logs.recording import export_recording

        path = export_recording(self.meshcat, self.recordings_dir / f"{self._recording}.html")
        self.recordings.append(path)
        self._recording = None

    @_timed
    def close(self) -> None:
        """Export the open recording, write the MCAP summary; idempotent."""
        if self.closed:
            return
        self._stop_recording()
        if self.station is not None and self._on_trajectory in self.station.trajectory_listeners:
            self.station.trajectory_listeners.remove(self._on_trajectory)
        if self.system is not None:
            self.system.active = False
        if self.log is not None:
            self.log.close()
        self.closed = True

    def __enter__(self) -> EpisodeLogger:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _knots(trajectory) -> dict[str, Any]:
    """Break times and values of a piecewise trajectory (start and end otherwise)."""
    import numpy as np

    times = (list(trajectory.get_segment_times()) if hasattr(trajectory, "get_segment_times")
             else [trajectory.start_time(), trajectory.end_time()])
    values = [np.asarray(trajectory.value(t)).reshape(-1).tolist() for t in times]
    return {"times": [float(t) for t in times], "q": values}


def logging_config(*, mcap: bool = True, meshcat: bool = False, record: str = "none",
                   **mcap_fields: Any) -> LoggingConfig:
    """A LoggingConfig from flat options (for the command line)."""
    return LoggingConfig(mcap=mcap, meshcat=meshcat, record=record,
                         mcap_config=dataclasses.replace(McapConfig(), **mcap_fields))


__all__ = [
    "EVENT_TOPICS",
    "EpisodeLogger",
    "LoggingConfig",
    "logging_config",
]
