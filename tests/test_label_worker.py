"""The label worker: label images rendered in a second process give what the episode's
own process gives, frame for frame, and a worker that dies leaves its frames to it.

A station in each process and a clip's label images: ``slow``.
"""

from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def kinematic():
    """A kinematic station embodiment of the default scenario, its scene, and a clip."""
    from pact_drake.human.simulator import SimulatedHuman

    from pact_drake.catalog import load_object_kinds
    from pact_drake.run.embodiment import _clip, make_embodiment
    from pact_drake.run.perception import PerceptionConfig
    from pact_drake.run.scene_state import SceneState
    from pact_drake.run.validate import load_person
    from pact_drake.scenario import load_scenario
    from pact_drake.world import CollaborationType

    sc = load_scenario("default", ["episode.fidelity=kinematic"])
    kinds = load_object_kinds()
    emb = make_embodiment(sc, "kinematic", seed=5, collaboration=CollaborationType.PICK_PLACE,
                          kinds=kinds, perception=PerceptionConfig(label_worker=False))
    scene = SceneState.fresh(sc.station.scene)
    emb.start_day(scene)
    human = SimulatedHuman(load_person("person_02"), 5)
    first = human.first_task(human.need_at(0, 10, scene.catalog, CollaborationType.PICK_PLACE))
    clip = _clip(first, scene, kinds, 5, 0, 0)
    yield sc, emb, scene, clip
    emb.close()


def _ready(worker) -> None:
    """Wait until ``worker`` has built its station."""
    deadline = time.monotonic() + 300
    while not worker.available:
        assert worker.failure is None and time.monotonic() < deadline, worker.failure
        time.sleep(0.1)


def _watch(emb, scene, clip, worker):
    from pact_drake.run.perception.station_sighting import watch_clip

    emb.start_day(scene)  # the same start for every watch
    return watch_clip(emb.station, emb.camera, clip, emb.perception, "kinematic",
                      set_down=lambda: emb._set_down(scene, clip), worker=worker).sighting


def test_a_clip_watched_with_a_worker_is_seen_as_without(kinematic):
    from pact_drake.run.perception.label_worker import LabelWorker

    sc, emb, scene, clip = kinematic
    alone = _watch(emb, scene, clip, None)
    worker = LabelWorker(sc, emb.station_scene)
    try:
        _ready(worker)
        shared = _watch(emb, scene, clip, worker)
        assert worker.failure is None
    finally:
        worker.close()
    # the control: the clip's frames differ (the person seen in some keypoints, not all;
    # objects seen in some frames), so equal results are not trivially equal
    assert alone.kp_visible.any() and not alone.kp_visible.all()
    assert alone.obj_visible.any()
    np.testing.assert_array_equal(shared.kp_visible, alone.kp_visible)
    np.testing.assert_array_equal(shared.obj_visible, alone.obj_visible)
    np.testing.assert_array_equal(shared.p_WC, alone.p_WC)


def test_a_frame_state_renders_the_image_the_station_renders(kinematic):
    _, emb, scene, _ = kinematic
    emb.start_day(scene)
    st, cam = emb.station, emb.camera
    before = cam.frame_state(st)
    q = st.fetch_positions()
    q[st.fetch_indices("head")[0]] += 0.6  # another view
    st.set_fetch_positions(q)
    after = cam.frame_state(st)
    np.testing.assert_array_equal(cam.label_of(st, after), cam.label(st))
    assert not np.array_equal(cam.label_of(st, before), cam.label(st))  # the control


def test_a_dead_worker_hands_its_frames_back(kinematic):
    from pact_drake.run.perception.kinematics import keypoints
    from pact_drake.run.perception.label_worker import FrameJob, LabelWorker, visibility

    sc, emb, scene, _ = kinematic
    emb.start_day(scene)
    st, cam = emb.station, emb.camera
    pose = st.person_pose()
    X = cam.X_WC(st)
    labels = np.array([int(st.object_body(o).index()) for o in st.object_ids()])
    job = FrameJob(0, cam.frame_state(st), X.rotation().matrix(), X.translation(),
                   keypoints(pose[None])[0], labels)
    worker = LabelWorker(sc, emb.station_scene)
    try:
        _ready(worker)
        worker.submit(job)
        answers, left = worker.collect()
        expected = visibility(cam, cam.label_of(st, job.state), job)
        assert left == [] and set(answers) == {0}
        for got, want in zip(answers[0], expected, strict=True):
            np.testing.assert_array_equal(got, want)
        os.kill(worker._proc.pid, signal.SIGKILL)
        worker._proc.wait(timeout=30)
        worker.submit(job)
        answers, left = worker.collect()
        assert answers == {} and [j.k for j in left] == [0]
        assert worker.failure is not None and not worker.available
    finally:
        worker.close()


def test_the_camera_pose_from_the_plant_is_the_sensors(kinematic):
    """``HeadCamera.X_WC`` (the mount's plant pose times X_TC) equals what the sensor's
    ``body_pose_in_world`` port computes through SceneGraph, bit for bit."""
    _, emb, scene, _ = kinematic
    emb.start_day(scene)
    st, cam = emb.station, emb.camera
    ih = st.fetch_indices("head")
    poses = []
    for pan, tilt in ((0.0, 0.0), (0.7, 0.3), (-1.1, -0.2)):
        q = st.fetch_positions()
        q[ih[0]], q[ih[1]] = pan, tilt
        st.set_fetch_positions(q)
        port = cam.sensor.body_pose_in_world_output_port().Eval(
            cam.sensor.GetMyContextFromRoot(st.context))
        mine = cam.X_WC(st).GetAsMatrix4()
        np.testing.assert_array_equal(mine, port.GetAsMatrix4())
        poses.append(mine)
    assert not np.allclose(poses[0], poses[1])  # the control: the pose follows the head
