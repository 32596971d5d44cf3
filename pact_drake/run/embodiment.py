"""Where the episode's person and robot act: the catalog alone, or a Drake station.

An embodiment performs the person's first task (returning what the robot perceives
of it) and executes the robot's assistance, keeping the :class:`SceneState` current.
The episode loop talks only to this interface, so it has no fidelity branches:

* :class:`CatalogEmbodiment` (fidelity ``none``): nothing is simulated or rendered; the
  robot watches the person's motion clip from where it stands, its view checked against
  the scene's boxes (:func:`~pact_drake.run.perception.observe_clip`), and the
  assistance is not executed (its outcome has no goals).
* :class:`StationEmbodiment` (``physics``, ``kinematic``): the person's motion clip
  is played in the station (physics) or stepped through kinematically, watched by the
  Fetch's head camera (:mod:`pact_drake.sim.head_camera`,
  :func:`~pact_drake.run.perception.station_sighting.watch_clip`), and the assistance is
  planned and executed by :class:`~pact_drake.sim.execution.AssistanceExecutor`.

Both perceive through the same tracker, recogniser and object reading
(:func:`pact_drake.run.perception.observe`), with the same seed per step.

``state()`` / ``restore()`` carry the simulated state through checkpoints.

``goal_check`` is the robot's physical feasibility check of a goal against a scene
catalog (:func:`planners.feasibility.check_goal_feasible`, the catalog's geometry
alone): the station embodiments have it, so the robot checks its inferred goals
before its ask decision; fidelity ``none`` executes nothing and has none (it stays
free of Drake).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from pact_drake.catalog import receptacle_under, world_to_surface
from pact_drake.run.perception import PerceptionConfig, observe, observe_clip, track
from pact_drake.run.scene_state import SceneState, move_object
from pact_drake.seeding import derive_seed
from pact_drake.world import (
    Assistance,
    CollaborationType,
    Goal,
    ObjectKind,
    Observation,
    Outcome,
    SceneCatalog,
    Task,
)

# The Fetch's torso height in its start configuration (stow) where nothing moves it.
STOW_TORSO = 0.0


def _clip(first: Task, scene: SceneState, kinds, seed: int, day: int, k: int):
    from pact_drake.human.motion import clip_for_task

    return clip_for_task(first, scene.catalog, kinds, scene.person_pose,
                         derive_seed(seed, "motion", day, k))


def _perception_rng(seed: int, day: int, k: int) -> np.random.Generator:
    return np.random.default_rng(derive_seed(seed, "perception", day, k))

FIDELITIES = ("physics", "hybrid", "kinematic", "none")


class Embodiment(Protocol):
    """What the episode loop needs of a fidelity."""

    fidelity: str
    # (goal, catalog) -> (feasible, reason); None where goals are not executed.
    goal_check: Callable[[Goal, SceneCatalog], tuple[bool, str]] | None

    def start_day(self, scene: SceneState) -> None:
        """Reset the world to ``scene`` (objects, the person, the robot)."""

    def perform(self, scene: SceneState, first: Task, *, day: int, k: int, hour: int
                ) -> Observation:
        """Perform the person's first task; update ``scene``; return what the robot saw."""

    def execute(self, scene: SceneState, assistance: Assistance) -> Outcome:
        """Carry out a non-empty assistance; update ``scene``; exceptions propagate."""

    def state(self) -> dict[str, Any]:
        """The simulated state for a checkpoint (empty when there is none)."""

    def restore(self, scene: SceneState, state: dict[str, Any]) -> None:
        """Put the world back into a checkpoint's ``state`` for ``scene``."""

    def close(self) -> None:
        """Release the processes it started (idempotent)."""


@dataclasses.dataclass
class CatalogEmbodiment:
    """Fidelity ``none``: the scene is the catalog; nothing is simulated or executed.

    The robot stands at the scene's ``robot_start`` with the torso down and watches
    the clip (head tracking, box visibility, the same tracker and recogniser).
    """

    collaboration: CollaborationType
    seed: int
    kinds: dict[str, ObjectKind]
    perception: PerceptionConfig
    fidelity: str = "none"
    goal_check: None = None

    def start_day(self, scene: SceneState) -> None:
        pass

    def perform(self, scene: SceneState, first: Task, *, day: int, k: int, hour: int
                ) -> Observation:
        clip = _clip(first, scene, self.kinds, self.seed, day, k)
        obs, _ = observe_clip(day=day, hour=hour, catalog=scene.catalog, kinds=self.kinds,
                              collaboration=self.collaboration, clip=clip,
                              task_text=first.text, base=tuple(scene.catalog.robot_start),
                              torso=STOW_TORSO, rng=_perception_rng(self.seed, day, k),
                              config=self.perception)
        scene.apply_first_task(first)
        x, y, _, yaw = clip.pelvis[-1]
        scene.person_pose = (float(x), float(y), float(yaw))
        return obs

    def execute(self, scene: SceneState, assistance: Assistance) -> Outcome:
        return Outcome(fidelity=self.fidelity, goals=())

    def state(self) -> dict[str, Any]:
        return {}

    def restore(self, scene: SceneState, state: dict[str, Any]) -> None:
        pass

    def close(self) -> None:
        pass


class StationEmbodiment:
    """Fidelities ``physics`` and ``kinematic``: a Drake station per scene (built lazily)."""

    def __init__(self, scenario, fidelity: str, *, seed: int, collaboration: CollaborationType,
                 kinds: dict[str, ObjectKind], perception: PerceptionConfig,
                 logger: Any = None) -> None:
        self.scenario = scenario
        self.fidelity = fidelity
        self.seed = seed
        self.collaboration = collaboration
        self.kinds = kinds
        self.perception = perception
        self.logger = logger
        self.station = None
        self.executor = None
        self.camera = None  # pact_drake.sim.head_camera.HeadCamera
        self.station_scene: str | None = None
        self._fetch_q0 = None
        self.frames_dir: Path | None = (Path(logger.run_dir) / "frames"
                                        if getattr(logger, "run_dir", None) else None)
        self.last_watch = None  # the last first task's Watch (sighting, keyframes, timing)
        self._label_worker = None  # pact_drake.run.perception.label_worker.LabelWorker

    def goal_check(self, goal: Goal, catalog: SceneCatalog) -> tuple[bool, str]:
        """The robot's feasibility check of ``goal`` in ``catalog`` (its scene knowledge)."""
        from pact_drake.planners.feasibility import check_goal_feasible

        verdict = check_goal_feasible(catalog, self.kinds, goal, self.scenario.planning)
        return verdict.feasible, verdict.reason

    # --- the station -----------------------------------------------------------
    def _ensure_station(self, scene: str) -> None:
        if self.station_scene == scene:
            return
        from pact_drake.run.perception.label_worker import camera_station
        from pact_drake.sim.execution import AssistanceExecutor

        self.close()  # a worker renders the old scene's station
        kwargs = dict(self.logger.station_kwargs()) if self.logger is not None else {}
        self.station, self.camera = camera_station(self.scenario, scene, kwargs)
        if self.logger is not None:
            self.logger.on_station(self.station)
        self._fetch_q0 = self.station.fetch_positions()
        self.executor = AssistanceExecutor(self.station, self.scenario.planning,
                                           derive_seed(self.seed, "execution", scene),
                                           self.fidelity)
        self.station_scene = scene

    def _worker(self):
        """The station's label worker, started at the first clip (None when off)."""
        if self._label_worker is None and self.perception.label_worker:
            from pact_drake.run.perception.label_worker import LabelWorker

            self._label_worker = LabelWorker(self.scenario, self.station_scene)
        return self._label_worker

    def close(self) -> None:
        """Stop the label worker, if any (the station stays usable)."""
        if self._label_worker is not None:
            self._label_worker.close()
            self._label_worker = None

    def start_day(self, scene: SceneState) -> None:
        """Objects to their catalog poses, the person and the Fetch to their starts."""
        from pact_drake.clips import standing_pose

        self._ensure_station(scene.scene)
        st = self.station
        for o in scene.catalog.objects:
            self._place_object(scene, o.id)
        st.set_person_pose(standing_pose(*scene.catalog.person_start))
        st.set_fetch_positions(self._fetch_q0)

    def _place_object(self, scene: SceneState, object_id: str) -> None:
        """Teleport an object to its resting pose in the current catalog."""
        from pydrake.math import RigidTransform, RollPitchYaw

        from pact_drake.catalog import resting_pose

        p, yaw = resting_pose(scene.catalog, self.kinds, object_id)
        self.station.set_object_pose(object_id, RigidTransform(RollPitchYaw(0, 0, yaw), p))

    def _object_positions(self, scene: SceneState) -> dict[str, tuple[float, float, float]]:
        return {o.id: tuple(float(x) for x in self.station.object_pose(o.id).translation())
                for o in scene.catalog.objects}

    def _sync_catalog(self, scene: SceneState, positions: dict[str, tuple]) -> None:
        """Objects on a receptacle update the catalog; dropped ones go back."""
        for o in scene.catalog.objects:
            p = positions[o.id]
            half = self.kinds[o.kind].size[2] / 2
            rec = receptacle_under(scene.catalog, p, half, self.perception.receptacle_tol_m)
            if rec is not None:
                scene.catalog = move_object(scene.catalog, o.id, rec.id,
                                            world_to_surface(rec, (p[0], p[1])), o.yaw)
            else:
                self._place_object(scene, o.id)

    # --- the person's first task -------------------------------------------------
    def perform(self, scene: SceneState, first: Task, *, day: int, k: int, hour: int
                ) -> Observation:
        from pact_drake.run.perception.station_sighting import watch_clip

        clip = _clip(first, scene, self.kinds, self.seed, day, k)
        catalog_before = scene.catalog
        # Hybrid fidelity simulates the person's clip as physics does.
        clip_fidelity = "physics" if self.fidelity == "hybrid" else self.fidelity
        watch = watch_clip(self.station, self.camera, clip, self.perception, clip_fidelity,
                           set_down=lambda: self._set_down(scene, clip), worker=self._worker())
        if clip_fidelity != "physics":
            self._jump_to_clip_end(scene, clip)
        after = self._object_positions(scene)
        if clip.pelvis:
            x, y, _, yaw = clip.pelvis[-1]
            scene.person_pose = (float(x), float(y), float(yaw))
        self.last_watch = watch
        frames = self._save_frames(watch, day, k)
        obs = observe(day=day, hour=hour, catalog=catalog_before, kinds=self.kinds,
                      collaboration=self.collaboration,
                      tr=track(watch.sighting, _perception_rng(self.seed, day, k),
                               self.perception.noise),
                      task_text=first.text, config=self.perception, frames=frames)
        self._sync_catalog(scene, after)
        return obs

    def _save_frames(self, watch, day: int, k: int) -> tuple[str, ...]:
        """Keyframe PNGs into ``frames/`` of the run directory (and the logger's MCAP)."""
        from pact_drake.sim.head_camera import png_bytes

        images = [(kf.time, png_bytes(kf.rgb), kf.R_WC, kf.p_WC) for kf in watch.keyframes]
        if self.logger is not None and hasattr(self.logger, "on_camera_frames"):
            self.logger.on_camera_frames(images, self.camera.config)
        if self.frames_dir is None:
            return ()
        self.frames_dir.mkdir(parents=True, exist_ok=True)
        paths = []
        for j, (_, png, _, _) in enumerate(images):
            path = self.frames_dir / f"day{day:02d}_step{k:02d}_{j}.png"
            path.write_bytes(png)
            paths.append(str(path))
        return tuple(paths)

    def _set_down(self, scene: SceneState, clip) -> None:
        """The clip's carried object at its place pose (bottom at ``place_position``)."""
        from pydrake.math import RigidTransform, RollPitchYaw

        x, y, z = clip.place_position
        p = (x, y, z + self.kinds[scene.catalog.object(clip.object_id).kind].size[2] / 2)
        self.station.set_object_pose(clip.object_id,
                                     RigidTransform(RollPitchYaw(0, 0, clip.place_yaw), p))

    def _jump_to_clip_end(self, scene: SceneState, clip) -> None:
        """Kinematic fidelity: the clip's end state without simulating it.

        The person stands in the clip's last pose and the carried object rests
        where the clip sets it down (bottom at ``place_position``, ``place_yaw``).
        """
        st = self.station
        if clip.pelvis:
            st.set_person_pose(np.array([*clip.pelvis[-1], *clip.joints[-1]], dtype=float))
        if clip.object_id is not None and clip.place_position is not None:
            self._set_down(scene, clip)

    # --- the robot's assistance ----------------------------------------------------
    def execute(self, scene: SceneState, assistance: Assistance) -> Outcome:
        outcome = self.executor.execute(assistance)
        self._sync_catalog(scene, self._object_positions(scene))
        x, y, _, yaw = self.station.person_pose()[:4]  # the person may have stepped aside
        scene.person_pose = (float(x), float(y), float(yaw))
        return outcome

    # --- checkpoints --------------------------------------------------------------
    def state(self) -> dict[str, Any]:
        """The station's full simulated state: time, plant q and v, the person, the Fetch hold."""
        if self.station is None:
            return {}
        st = self.station
        ctx = st.plant_context()
        return {
            "station": {
                "time": float(st.time),
                "q": [float(x) for x in st.plant.GetPositions(ctx)],
                "v": [float(x) for x in st.plant.GetVelocities(ctx)],
                "person": [float(x) for x in st.person_pose()],
                "fetch_hold": [float(x) for x in st.fetch_positions()],
            },
            "executor_goal_count": int(self.executor.goal_count),
        }

    def restore(self, scene: SceneState, state: dict[str, Any]) -> None:

        self._ensure_station(scene.scene)
        saved = state["station"]
        st = self.station
        st.context.SetTime(saved["time"])
        ctx = st.plant_context()
        st.plant.SetPositions(ctx, np.array(saved["q"]))
        st.plant.SetVelocities(ctx, np.array(saved["v"]))
        st.set_person_pose(np.array(saved["person"]))
        st.hold_fetch(np.array(saved["fetch_hold"]))
        st.simulator.Initialize()
        self.executor.goal_count = int(state["executor_goal_count"])


def make_embodiment(scenario, fidelity: str, *, seed: int, collaboration: CollaborationType,
                    kinds: dict[str, ObjectKind], perception: PerceptionConfig,
                    logger: Any = None) -> Embodiment:
    """The embodiment of ``fidelity`` (one of :data:`FIDELITIES`)."""
    if fidelity == "none":
        return CatalogEmbodiment(collaboration, seed, kinds, perception)
    if fidelity in ("physics", "hybrid", "kinematic"):
        return StationEmbodiment(scenario, fidelity, seed=seed, collaboration=collaboration,
                                 kinds=kinds, perception=perception, logger=logger)
    raise ValueError(f"episode.fidelity '{fidelity}' is not one of {FIDELITIES}")
