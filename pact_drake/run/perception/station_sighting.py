"""The head camera's view of a first task in the station (fidelities physics, kinematic).

:func:`watch_clip` plays (physics) or steps through (kinematic) the person's clip with
the Fetch's head tracking the person, and at every camera frame reads the camera pose,
the simulated person's pose and the object poses off the station; every
``PerceptionConfig.label_every`` frames it renders the label image to decide which
keypoints and objects are visible (the frames between keep that visibility), and it
renders colour keyframes. A label worker (:mod:`.label_worker`) may render label images
in a second process; the images, and so the sighting, are the same.

* physics: the head follows a commanded trajectory (its PD controllers track it) and a
  simulator monitor takes the frames while ``Station.play_clip`` simulates;
* kinematic: each frame's state is set directly (person, carried object, head), the
  clip's end state is then set by the embodiment.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pact_drake.run.perception.config import PerceptionConfig
from pact_drake.run.perception.kinematics import keypoints
from pact_drake.run.perception.pose_tracker import (
    Sighting,
    frame_times,
    head_track,
    person_poses,
)
from pact_drake.world import MotionClip

WORKER_BACKLOG = 2  # kinematic: frames a label worker may have waiting before one is rendered here


@dataclass
class Keyframe:
    """A colour keyframe: station time, image, camera pose (R_WC, p_WC)."""

    time: float
    rgb: np.ndarray
    R_WC: np.ndarray
    p_WC: np.ndarray


@dataclass
class Watch:
    """What watching a clip produced: the sighting, keyframes, label-image render time per
    frame rendered in this process (wall clock, and this process's CPU time: on a shared
    machine the latter is the cost of the render itself; a label worker's frames are not
    timed)."""

    sighting: Sighting
    keyframes: list[Keyframe] = field(default_factory=list)
    render_ms_per_frame: float = 0.0
    render_cpu_ms_per_frame: float = 0.0


def keyframe_indices(n_frames: int, count: int) -> set[int]:
    """``count`` frames spread evenly inside the clip (not its first and last frame)."""
    if n_frames == 0 or count <= 0:
        return set()
    return {int(round(x)) for x in np.linspace(0, n_frames - 1, count + 2)[1:-1]}


def watch_clip(station, camera, clip: MotionClip, config: PerceptionConfig, fidelity: str,
               set_down: Callable[[], None] | None = None, worker=None) -> Watch:
    """Watch ``clip`` in ``station`` through ``camera`` (a HeadCamera). ``worker``: a
    :class:`~pact_drake.run.perception.label_worker.LabelWorker` for this station, which
    renders label images once it is ready: all of them while physics plays the clip
    (they overlap the simulation); in kinematic, each one it can take without falling
    behind (:data:`WORKER_BACKLOG`), the rest here. The result is the same with or
    without it."""
    from pydrake.systems.framework import EventStatus
    from pydrake.trajectories import PiecewisePolynomial

    from pact_drake.run.perception.label_worker import FrameJob, visibility
    from pact_drake.sim.human_animator import X_HO_CARRY

    st = station
    times = frame_times(clip, config.camera_rate_hz)
    T = len(times)
    planned = person_poses(clip, times)
    # physics: the commanded q (the PD set point); kinematic: where the Fetch is
    q_cmd = np.array(st.command_source.desired(st.context)[0] if fidelity == "physics"
                     else st.fetch_positions(), float)
    ib, it, ih = st.fetch_indices("base"), st.fetch_indices("torso"), st.fetch_indices("head")
    base = tuple(float(x) for x in q_cmd[ib])
    torso = float(q_cmd[it][0])
    head = head_track(base, torso, planned, 1.0 / config.camera_rate_hz,
                      start=(float(q_cmd[ih][0]), float(q_cmd[ih][1])))
    ids = tuple(st.object_ids())
    labels = np.array([int(st.object_body(o).index()) for o in ids])
    out = dict(R=np.zeros((T, 3, 3)), p=np.zeros((T, 3)), person=np.zeros((T, 18)),
               kp=np.zeros((T, 17), bool), obj=np.zeros((T, len(ids), 3)),
               ov=np.zeros((T, len(ids)), bool))
    keys = keyframe_indices(T, config.keyframes)
    watch = Watch(Sighting(times, out["R"], out["p"], head, out["person"], out["kp"], ids,
                           out["obj"], out["ov"]))
    render_s = [0.0, 0.0]
    every = max(1, int(config.label_every))
    seen: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # rendered frame -> (kp, ov)

    def render_here(job: FrameJob) -> None:
        t0, c0 = time.perf_counter(), time.process_time()
        label = camera.label_of(st, job.state)
        render_s[0] += time.perf_counter() - t0
        render_s[1] += time.process_time() - c0
        seen[job.k] = visibility(camera, label, job)

    def record(k: int) -> None:
        X_WC = camera.X_WC(st)
        pose = st.person_pose()
        out["R"][k], out["p"][k], out["person"][k] = X_WC.rotation().matrix(), \
            X_WC.translation(), pose
        for m, oid in enumerate(ids):
            out["obj"][k, m] = st.object_pose(oid).translation()
        if k % every == 0:  # a rendered frame; those between keep its visibility
            job = FrameJob(k, camera.frame_state(st), out["R"][k].copy(), out["p"][k].copy(),
                           keypoints(pose[None])[0], labels)
            if worker is not None and worker.available and (
                    fidelity == "physics" or worker.backlog < WORKER_BACKLOG):
                worker.submit(job)
            else:
                render_here(job)
        if k in keys:
            watch.keyframes.append(Keyframe(float(st.context.get_time()), camera.color(st),
                                            out["R"][k].copy(), out["p"][k].copy()))

    if fidelity == "physics" and T >= 2:
        samples = np.repeat(q_cmd[:, None], T, axis=1)
        samples[ih] = head.T
        traj = PiecewisePolynomial.FirstOrderHold(times - times[0], samples)
        t_start = st.context.get_time()
        st.command_source.set_trajectory(st.context, traj, t_start)
        nxt = [0]

        def monitor(ctx) -> EventStatus:
            s = ctx.get_time() - t_start + times[0]
            while nxt[0] < T and s >= times[nxt[0]] - 1e-6:
                record(nxt[0])
                nxt[0] += 1
            return EventStatus.Succeeded()

        st.simulator.set_monitor(monitor)
        try:
            st.play_clip(clip)
        finally:
            st.simulator.clear_monitor()
        for k in range(nxt[0], T):  # frames after the last step (none normally)
            record(k)
    else:
        carried = clip.object_id
        for k, t in enumerate(times):
            st.set_person_pose(planned[k])
            if carried is not None and clip.pick_time <= t < clip.place_time:
                X_WH = st.animator.kinematics.hand_pose(planned[k])
                st.set_object_pose(carried, X_WH @ X_HO_CARRY)
            elif carried is not None and t >= clip.place_time and set_down is not None:
                set_down()
            q = q_cmd.copy()
            q[ih] = head[k]
            st.set_fetch_positions(q)
            record(k)
    here = len(seen)
    if worker is not None:
        answers, left = worker.collect()
        seen.update(answers)
        for job in left:
            render_here(job)
        here += len(left)
    for k in range(T):
        out["kp"][k], out["ov"][k] = seen[k] if k in seen else (out["kp"][k - 1],
                                                                 out["ov"][k - 1])
    watch.render_ms_per_frame = 1000.0 * render_s[0] / max(here, 1)
    watch.render_cpu_ms_per_frame = 1000.0 * render_s[1] / max(here, 1)
    return watch
