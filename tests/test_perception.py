"""Perception without rendering: kinematics, visibility, the tracker, objects, the recogniser.

The station's rendered path (head camera, label-image visibility, none vs kinematic
agreement, frames in MCAP) is in tests/test_perception_station.py.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.run.perception import PerceptionConfig, observe, observe_clip, track
from pact_drake.run.perception.activity_model import (
    ACTIVITIES,
    KEYPOINTS,
    METADATA,
    N_FEATURES,
    WEIGHTS,
    features,
    metadata,
    recognizer,
)
from pact_drake.run.perception.kinematics import (
    KP,
    PAN_LIMITS,
    TILT_LIMITS,
    aim_head,
    camera_pose,
    humanoid_frames,
    keypoints,
)
from pact_drake.run.perception.object_tracking import held_object, moved_object
from pact_drake.run.perception.pose_tracker import NoiseModel, Sighting, Track, kinematic_sighting
from pact_drake.run.perception.training_data import sample, window_visible
from pact_drake.run.perception.visibility import CameraModel, Occluders, visible_points
from pact_drake.world import Box, CollaborationType, Furniture, Task

KINDS = load_object_kinds()
CAM = CameraModel()


def test_humanoid_and_head_kinematics_match_drake():
    from pydrake.multibody.plant import MultibodyPlant

    from pact_drake.fetch import load_fetch_spec
    from pact_drake.sim.fetch_plant import add_fetch
    from pact_drake.sim.head_camera import X_TC
    from pact_drake.sim.human_animator import HumanoidKinematics

    rng = np.random.default_rng(3)
    hk = HumanoidKinematics()
    for _ in range(3):
        pose = np.concatenate([rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 1),
                               rng.uniform(-1.2, 1.2, 14)])
        ours = humanoid_frames(pose[None])
        for name, X in hk.body_poses(pose).items():
            np.testing.assert_allclose(ours[name][1][0], X.translation(), atol=1e-12)
            np.testing.assert_allclose(ours[name][0][0], X.rotation().matrix(), atol=1e-12)
    plant = MultibodyPlant(0.0)
    fetch = add_fetch(plant)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    spec = load_fetch_spec()
    q = spec.configuration("stow", base=(1.0, -2.0, 0.7))
    q[spec.index("torso_lift_joint")] = 0.2
    q[spec.index("head_pan_joint")], q[spec.index("head_tilt_joint")] = 0.4, -0.3
    plant.SetPositions(ctx, fetch, q)
    X_WC = plant.GetBodyByName("head_tilt_link").EvalPoseInWorld(ctx) @ X_TC
    R, p = camera_pose((1.0, -2.0, 0.7), 0.2, 0.4, -0.3)
    np.testing.assert_allclose(p, X_WC.translation(), atol=1e-9)
    np.testing.assert_allclose(R, X_WC.rotation().matrix(), atol=1e-9)


@pytest.mark.parametrize("target", [(3.0, 1.0, 1.2), (0.5, -2.0, 0.3), (-4.0, 0.5, 1.0)])
def test_aim_head_points_the_camera_within_limits(target):
    base, torso = (0.0, 0.0, 0.0), 0.1
    pan, tilt = aim_head(base, torso, np.array(target))
    assert PAN_LIMITS[0] <= pan <= PAN_LIMITS[1] and TILT_LIMITS[0] <= tilt <= TILT_LIMITS[1]
    R, p = camera_pose(base, torso, pan, tilt)
    u, v, z = CAM.project(R, p, np.array(target))
    if abs(np.arctan2(target[1], target[0])) < PAN_LIMITS[1]:  # reachable: near the centre
        assert abs(u - CAM.width / 2) < 12 and abs(v - CAM.height / 2) < 12 and z > 0
    else:  # behind the robot: pan saturates, the target is out of view
        assert abs(pan) == PAN_LIMITS[1] and not CAM.in_view(R, p, np.array(target))
    slow = aim_head(base, torso, np.array(target), previous=(0.0, 0.0), dt=0.1)
    assert abs(slow[0]) <= 0.157 + 1e-9  # head speed 1.57 rad/s


def test_box_visibility_frustum_and_occlusion():
    R, p = camera_pose((0.0, 0.0, 0.0), 0.0, 0.0, 0.0)  # looking along +x
    wall = Occluders(np.array([[2.0, 0.0, 1.0]]), np.array([[0.05, 0.5, 1.0]]), np.zeros(1))
    pts = np.array([[1.5, 0.0, 1.0],   # in front of the wall
                    [3.0, 0.0, 1.0],   # behind it
                    [3.0, 1.5, 1.0],   # beside it, in view
                    [-2.0, 0.0, 1.0],  # behind the camera
                    [2.0, 0.0, 1.0]])  # inside the box
    assert visible_points(CAM, wall, R, p, pts).tolist() == [True, False, True, False, False]
    batched = visible_points(CAM, wall, R[None].repeat(2, 0), p[None].repeat(2, 0),
                             np.stack([pts, pts]))
    assert batched.shape == (2, 5) and batched[1].tolist() == batched[0].tolist()
    scene = load_scene("apartment")
    occ = Occluders.of_scene(scene)
    assert len(occ.yaws) == sum(len(f.boxes) for f in scene.furniture) + len(scene.walls)


def _type2_task(cat, motion="read"):
    obj = next(o for o in cat.objects if o.receptacle == "kitchen_counter")
    rec = cat.receptacle("coffee_table") if any(r.id == "coffee_table" for r in cat.receptacles) \
        else cat.receptacles[0]
    return Task("activity", "read it", obj.id, obj.kind, obj.category, rec.id, motion=motion)


def _clip(cat, task, seed=0):
    from pact_drake.human.motion import clip_for_task

    return clip_for_task(task, cat, KINDS, cat.person_start, seed)


def _blocked_on_stacked_axes(occ: Occluders, origin, points, shrink: float = 0.005):
    """The slab test as it was written first: all three axes at once on (N, B, 3)."""
    pts, o = np.asarray(points, float), np.asarray(origin, float)
    near = np.linalg.norm(occ.centers - o, axis=1) <= (
        np.linalg.norm(pts - o, axis=1).max() + np.linalg.norm(occ.halves, axis=1))
    c, s = np.cos(occ.yaws[near]), np.sin(occ.yaws[near])
    h = np.maximum(occ.halves[near] - shrink, 1e-4)
    do, d = o - occ.centers[near], pts - o
    a = np.stack([c * do[:, 0] + s * do[:, 1], -s * do[:, 0] + c * do[:, 1], do[:, 2]], -1)
    dl = np.stack([c * d[:, None, 0] + s * d[:, None, 1], -s * d[:, None, 0] + c * d[:, None, 1],
                   np.broadcast_to(d[:, None, 2], (len(pts), len(c)))], -1)
    inv = 1.0 / np.where(np.abs(dl) < 1e-12, 1e-12, dl)
    t1, t2 = (-h - a) * inv, (h - a) * inv
    t_in = np.maximum(np.minimum(t1, t2).max(axis=-1), 0.0)
    t_out = np.minimum(np.maximum(t1, t2).min(axis=-1), 1.0)
    return (t_in <= t_out).any(axis=-1)


@pytest.mark.parametrize("scene", ["apartment", "loft"])
def test_the_slab_test_axis_by_axis_is_the_stacked_one(scene):
    occ = Occluders.of_scene(load_scene(scene))
    lo, hi = occ.centers.min(axis=0), occ.centers.max(axis=0)
    rng = np.random.default_rng(2)
    verdicts, wider = [], 0
    for _ in range(60):
        origin = np.array([*rng.uniform(lo[:2], hi[:2]), rng.uniform(0.9, 1.6)])
        pts = np.column_stack([rng.uniform(lo[:2], hi[:2], (40, 2)), rng.uniform(0, 1.8, 40)])
        pts[:4, 0] = origin[0]  # rays with no x or no z component
        pts[4:8, 2] = origin[2]
        got = occ.blocked(origin, pts)
        assert got.tolist() == _blocked_on_stacked_axes(occ, origin, pts).tolist()
        verdicts += got.tolist()
        wider += int((got != _blocked_on_stacked_axes(occ, origin, pts, shrink=-0.2)).sum())
    assert 0.2 < np.mean(verdicts) < 0.9  # both verdicts, often
    assert wider > 0  # positive control: boxes 20 cm larger block other rays


def test_tracker_noise_visibility_and_seed():
    cat = load_scene("apartment")
    clip = _clip(cat, _type2_task(cat))
    sight = kinematic_sighting(clip, cat, KINDS, cat.robot_start, 0.0, 5.0, CAM)
    a = track(sight, np.random.default_rng(7))
    b = track(sight, np.random.default_rng(7))
    np.testing.assert_array_equal(np.nan_to_num(a.keypoints, nan=-9), np.nan_to_num(b.keypoints,
                                                                                    nan=-9))
    assert np.isnan(a.keypoints[~a.kp_visible]).all()
    assert np.isfinite(a.keypoints[a.kp_visible]).all()
    assert not (a.kp_visible & ~sight.kp_visible).any()  # never sees a hidden part
    err = (a.keypoints - keypoints(sight.person))[a.kp_visible]
    depth = np.linalg.norm(keypoints(sight.person) - sight.p_WC[:, None], axis=-1)[a.kp_visible]
    sigma = NoiseModel().kp_sigma0 + NoiseModel().kp_sigma_per_m * depth
    assert 0.8 < np.std(err / sigma[:, None]) < 1.2  # calibrated: errors at the model's sigma
    assert 0.0 < a.visible_fraction <= 1.0


def test_features_use_the_neck_when_the_hips_are_hidden():
    """The recogniser's input: finite, cut to the frames from the first to the last
    sighting, and still informative (neck-relative keypoints, heights) with the pelvis
    hidden behind a counter; nothing where the person was not seen."""
    cat = load_scene("apartment")
    clip = _clip(cat, _type2_task(cat, "cook"))
    sight = kinematic_sighting(clip, cat, KINDS, cat.robot_start, 0.0, 5.0, CAM)
    tr = track(sight, np.random.default_rng(3))
    x, mask = features(tr)
    seen = np.flatnonzero(tr.person_visible)
    assert x.shape == (seen[-1] - seen[0] + 1, N_FEATURES) and np.isfinite(x).all()
    assert mask.sum() == len(seen) and not x[~mask].any()
    K = len(KEYPOINTS)
    hidden = Track(tr.times, tr.keypoints.copy(), tr.kp_visible.copy(), tr.pelvis_yaw,
                   tr.person_visible, tr.objects, tr.obj_pos, tr.obj_visible)
    hidden.keypoints[:, KP["pelvis"]] = np.nan
    hidden.kp_visible[:, KP["pelvis"]] = False
    xh, mh = features(hidden)
    np.testing.assert_array_equal(mh, mask)  # the person still counts as seen
    assert not xh[:, : 3 * K].any()  # no pelvis reference: those coordinates are 0
    neck = slice(3 * K + 3, 6 * K)  # the other keypoints relative to the neck
    np.testing.assert_array_equal(xh[:, neck], x[:, neck])
    assert xh[mh, neck].any() and not xh[:, 3 * K: 3 * K + 3].any()


def test_vectorised_person_poses_match_sample_clip():
    from pact_drake.clips import sample_clip
    from pact_drake.run.perception.pose_tracker import frame_times, person_poses

    cat = load_scene("apartment")
    for seed in range(6):
        obj, rec = cat.objects[seed], cat.receptacles[seed + 3]
        task = Task("activity", "", obj.id, obj.kind, obj.category, rec.id, motion="eat")
        clip = _clip(cat, task, seed)
        t = frame_times(clip, 5.0)
        d = person_poses(clip, t) - np.array([sample_clip(clip, x) for x in t])
        d[:, 3] = np.remainder(d[:, 3] + np.pi, 2 * np.pi) - np.pi
        assert np.abs(d).max() < 1e-9


def _synthetic_track(cat, carry: bool) -> Track:
    """The person's right hand carries object 0 from its receptacle to another one."""
    obj = cat.objects[0]
    kinds_obj = KINDS[obj.kind]
    from pact_drake.catalog import resting_pose

    start = np.array(resting_pose(cat, KINDS, obj.id)[0])
    target = next(r for r in cat.receptacles if r.id != obj.receptacle and r.clearance is None)
    end = np.array([target.center[0], target.center[1], target.center[2] + kinds_obj.size[2] / 2])
    T = 30
    s = np.clip((np.arange(T) - 5) / 20, 0, 1)[:, None]
    hand = start + s * (end - start) + np.array([0, 0, 0.08])
    kps = np.full((T, 17, 3), np.nan)
    kps[:, KP["r_hand"]] = hand
    obj_pos = np.zeros((T, 2, 3))
    obj_pos[:, 0] = start + s * (end - start) if carry else start
    obj_pos[:, 1] = resting_pose(cat, KINDS, cat.objects[1].id)[0]
    vis = np.zeros((T, 17), bool)
    vis[:, KP["r_hand"]] = True
    return Track(np.arange(T) * 0.2, kps, vis, np.zeros(T), np.ones(T, bool),
                 (obj.id, cat.objects[1].id), obj_pos, np.ones((T, 2), bool))


def test_held_and_moved_object_from_the_track():
    cat = load_scene("apartment")
    cfg = PerceptionConfig()
    tr = _synthetic_track(cat, carry=True)
    target = next(r for r in cat.receptacles if r.id != cat.objects[0].receptacle
                  and r.clearance is None)
    held = held_object(tr, cfg)
    assert held == cat.objects[0].id
    assert moved_object(tr, cat, KINDS, cfg, held) == (cat.objects[0].id,
                                                       cat.objects[0].receptacle, target.id)
    still = _synthetic_track(cat, carry=False)
    assert held_object(still, cfg) is None
    assert moved_object(still, cat, KINDS, cfg, None) == (None, None, None)
    hidden = _synthetic_track(cat, carry=True)
    hidden.obj_visible[:] = False
    assert held_object(hidden, cfg) is None  # not seen: unknown


def test_model_ships_small_with_its_metadata():
    assert WEIGHTS.stat().st_size + METADATA.stat().st_size < 1_000_000
    meta = metadata()
    assert meta["classes"] == list(ACTIVITIES) and isinstance(meta["training_seed"], int)
    assert meta["val_top1"] >= 0.9


def test_recogniser_on_held_out_clips(one_torch_thread):
    """Held-out scene (cottage) and seed, clips whose activity was in view: top-1 >= 0.8,
    top-3 >= 0.9 (chance: 1/20, 3/20; the shipped model scores 26/27 and 27/27 here;
    benchmarks/perception.py measures the accuracy on many more held-out first tasks)."""
    cat = load_scene("cottage")
    occ = Occluders.of_scene(cat)
    rng = np.random.default_rng(12345)
    rec = recognizer()
    hits1 = hits3 = n = 0
    for label in ACTIVITIES * 2:
        s = sample(cat, KINDS, label, rng, occ=occ, near_person=1.0, with_objects=False)
        est = rec.classify(s.track)
        if est.probability is None or window_visible(s.sighting) < 0.5:
            continue  # the activity itself was not in view
        n += 1
        hits1 += est.label == label
        hits3 += label in [a for a, _ in est.top3]
        assert len(est.top3) == 3 and est.top3[0][1] >= est.top3[1][1] >= est.top3[2][1]
    assert n >= 15 and hits1 / n >= 0.8 and hits3 / n >= 0.9


def test_observation_reads_only_what_was_seen(one_torch_thread):
    cat = load_scene("apartment")
    task = _type2_task(cat)
    clip = _clip(cat, task)
    cfg = PerceptionConfig()
    kw = dict(day=0, hour=9, catalog=cat, kinds=KINDS, collaboration=CollaborationType.FREE_FORM,
              clip=clip, base=cat.robot_start, torso=0.0, config=cfg)
    obs, sight = observe_clip(task_text="QX7 marker", rng=np.random.default_rng(1), **kw)
    assert obs.task_text is None and "QX7" not in json.dumps(obs.__dict__, default=str)
    assert obs.activity in ACTIVITIES and 0 < obs.activity_probability <= 1
    assert [a for a, _ in obs.activity_top3][0] == obs.activity
    assert obs.person_visible_fraction == pytest.approx(
        track(sight, np.random.default_rng(1), cfg.noise).visible_fraction, abs=1e-4)
    # blindfolded: a wall in front of the camera hides everything -> unknown, nothing held
    R, p = sight.R_WC[0], sight.p_WC[0]
    blind = dataclass_replace_sighting(sight)
    obs_blind = observe(day=0, hour=9, catalog=cat, kinds=KINDS,
                        collaboration=CollaborationType.FREE_FORM,
                        tr=track(blind, np.random.default_rng(1)), task_text=None, config=cfg)
    assert obs_blind.activity == "unknown" and obs_blind.activity_probability is None
    assert (obs_blind.held_object, obs_blind.moved_object, obs_blind.interacted) == (None,) * 3
    assert R.shape == (3, 3) and p.shape == (3,)
    # Type 1 keeps the first task's text
    obs1, _ = observe_clip(task_text="put the cup away", rng=np.random.default_rng(1),
                           **{**kw, "collaboration": CollaborationType.PICK_PLACE})
    assert obs1.task_text == "put the cup away" and obs1.held_object is None


def dataclass_replace_sighting(sight: Sighting) -> Sighting:
    import dataclasses

    return dataclasses.replace(sight, kp_visible=np.zeros_like(sight.kp_visible),
                               obj_visible=np.zeros_like(sight.obj_visible))


def test_occluding_furniture_hides_the_person():
    """A tall cabinet between the robot and the person: no keypoint is seen."""
    cat = load_scene("apartment")
    clip = _clip(cat, _type2_task(cat))
    sight = kinematic_sighting(clip, cat, KINDS, cat.robot_start, 0.0, 5.0, CAM)
    k = int(np.argmax(sight.kp_visible.sum(axis=1)))
    chest = sight.person[k, :3]
    mid = (np.asarray(sight.p_WC[k]) + chest) / 2
    d = chest[:2] - sight.p_WC[k][:2]
    screen = Furniture("screen", "screen", "x", (Box((mid[0], mid[1], 1.2), (0.05, 3.0, 2.4),
                                                     float(np.arctan2(d[1], d[0]))),))
    import dataclasses

    walled = dataclasses.replace(cat, furniture=(*cat.furniture, screen))
    hidden = kinematic_sighting(clip, walled, KINDS, cat.robot_start, 0.0, 5.0, CAM)
    assert sight.kp_visible[k].sum() >= 5 and hidden.kp_visible[k].sum() == 0


def test_fidelity_none_perception_imports_no_drake(tmp_path):
    code = textwrap.dedent("""
        import sys
        from pact_drake.catalog import load_object_kinds
        from pact_drake.run.embodiment import make_embodiment
        from pact_drake.run.perception import PerceptionConfig
        from pact_drake.run.scene_state import SceneState
        from pact_drake.world import CollaborationType, Task
        import torch; torch.set_num_threads(1)
        emb = make_embodiment(None, "none", seed=3, collaboration=CollaborationType.FREE_FORM,
                              kinds=load_object_kinds(), perception=PerceptionConfig())
        scene = SceneState.fresh("apartment")
        obj = scene.catalog.objects[0]
        rec = scene.catalog.receptacles[2]
        task = Task("activity", "x", obj.id, obj.kind, obj.category, rec.id, motion="drink")
        obs = emb.perform(scene, task, day=0, k=0, hour=9)
        assert scene.person_pose != tuple(scene.catalog.person_start)
        assert not [m for m in sys.modules if m.startswith("pydrake")], "pydrake imported"
        print(obs.activity)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] in (*ACTIVITIES, "unknown")
