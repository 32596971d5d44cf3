"""Kinematic motion clips for the humanoid (models/human/humanoid.urdf).

A clip is keyframes of the floating pelvis (x, y, z, yaw) and the 14
HUMANOID_JOINTS angles, linearly interpolated by the station. Joint
conventions follow the URDF: 0 = standing with arms at the sides; pitch,
elbow, wrist and knee positive = flexion (limb forward / bent), spine and
neck positive = bend forward, shoulder roll positive = arm raised sideways.
The pelvis frame is at the hip-joint centre, 0.93 m up when standing.

Clips are plausible, not physical: the person walks a straight line (turn,
walk, turn) to a standoff in front of a receptacle (the free side nearest to
where they come from), reaches with a simple sagittal-plane solution (lean
the spine, squat for low surfaces, point the arm at the target), and plays
small cyclic motions for activities (read, type, watch, brush teeth, cook,
stir, drink, eat, exercise, wipe, ...). Furniture is not avoided.

``pick_place`` clips carry the object: it rides in the right hand from
``pick_time`` to ``place_time`` and is set down at ``place_position`` (its
bottom centre on the target surface, at a free spot away from the objects
already there). Type 2 (activity) clips fetch the helpful object the person
uses, do the activity at the receptacle, and set the object down there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pact_drake.world import (
    HUMANOID_JOINTS,
    MotionClip,
    ObjectKind,
    Receptacle,
    SceneCatalog,
    Task,
    Vec3,
)

N_JOINTS = len(HUMANOID_JOINTS)
_J = {name: k for k, name in enumerate(HUMANOID_JOINTS)}
SEAT_KINDS = frozenset({"sofa", "bed", "armchair", "chair", "bench"})
SITTING_MOTIONS = frozenset(
    {"read", "type", "watch", "eat", "sit", "rest", "write", "play", "call", "drink"}
)


@dataclass(frozen=True)
class MotionConfig:
    """Timing and geometry of the clips (SI units)."""

    pelvis_height: float = 0.93  # standing, hip-joint centre above the floor
    walk_speed: float = 1.0  # m/s
    turn_speed: float = 2.0  # rad/s
    stride_period: float = 1.0  # s per gait cycle
    keyframe_dt: float = 0.25  # s between walking keyframes
    standoff: float = 0.30  # pelvis distance beyond the surface edge
    reach_time: float = 0.8
    grasp_time: float = 0.3
    retract_time: float = 0.6
    sit_time: float = 1.0
    activity_time: float = 6.0
    activity_period: float = 1.2
    chair_height: float = 0.47  # virtual chair in front of desks and tables
    shoulder_above_spine: float = 0.36
    spine_above_pelvis: float = 0.10
    shoulder_side: float = 0.20
    arm_length: float = 0.65  # shoulder to palm
    place_margin: float = 0.02  # clearance to the surface edge and other objects


def joints(**angles: float) -> tuple[float, ...]:
    """A joint vector in HUMANOID_JOINTS order; unspecified joints are 0."""
    q = [0.0] * N_JOINTS
    for name, value in angles.items():
        q[_J[name]] = float(value)
    return tuple(q)


STAND = joints()
CARRY = joints(r_shoulder_pitch=0.5, r_elbow=1.3, r_wrist=0.2)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def surface_point(rec: Receptacle, xy: tuple[float, float]) -> tuple[float, float]:
    """World xy of a point given in the receptacle's surface frame S."""
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    return rec.center[0] + c * xy[0] - s * xy[1], rec.center[1] + s * xy[0] + c * xy[1]


def _inside_furniture(catalog: SceneCatalog, xy: tuple[float, float]) -> bool:
    for f in catalog.furniture:
        for b in f.boxes:
            c, s = math.cos(-b.yaw), math.sin(-b.yaw)
            dx, dy = xy[0] - b.center[0], xy[1] - b.center[1]
            u, v = c * dx - s * dy, s * dx + c * dy
            if abs(u) < b.size[0] / 2 + 0.15 and abs(v) < b.size[1] / 2 + 0.15:
                return True
    return False


def standoff_pose(
    catalog: SceneCatalog, rec: Receptacle, from_xy: tuple[float, float], cfg: MotionConfig
) -> tuple[float, float, float]:
    """(x, y, yaw) in front of ``rec`` facing it: the free side nearest ``from_xy``."""
    options = []
    for axis, sign in ((0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)):
        local = [0.0, 0.0]
        local[axis] = sign * (rec.extent[axis] / 2 + cfg.standoff)
        xy = surface_point(rec, (local[0], local[1]))
        yaw = math.atan2(rec.center[1] - xy[1], rec.center[0] - xy[0])
        try:
            in_room = catalog.room(rec.room).contains(xy)
        except KeyError:
            in_room = True
        free = in_room and not _inside_furniture(catalog, xy)
        dist = math.hypot(xy[0] - from_xy[0], xy[1] - from_xy[1])
        options.append((not free, dist, (xy[0], xy[1], yaw)))
    options.sort(key=lambda o: (o[0], o[1]))
    return options[0][2]


class _ClipBuilder:
    """Accumulates keyframes; every append advances time strictly."""

    def __init__(self, start: tuple[float, float, float], cfg: MotionConfig) -> None:
        self.cfg = cfg
        self.times: list[float] = [0.0]
        self.pelvis: list[tuple[float, float, float, float]] = [
            (start[0], start[1], cfg.pelvis_height, start[2])
        ]
        self.joints: list[tuple[float, ...]] = [STAND]

    @property
    def t(self) -> float:
        return self.times[-1]

    @property
    def pose(self) -> tuple[float, float, float, float]:
        return self.pelvis[-1]

    def key(self, dt: float, pelvis: tuple[float, float, float, float], q: tuple[float, ...]):
        self.times.append(self.t + max(dt, 1e-3))
        self.pelvis.append(tuple(float(v) for v in pelvis))  # type: ignore[arg-type]
        self.joints.append(tuple(float(v) for v in q))

    def hold(self, dt: float) -> None:
        self.key(dt, self.pose, self.joints[-1])

    def turn_to(self, yaw: float, q: tuple[float, ...]) -> None:
        x, y, z, yaw0 = self.pose
        dyaw = _wrap(yaw - yaw0)
        if abs(dyaw) < 1e-3:
            return
        self.key(abs(dyaw) / self.cfg.turn_speed + 0.1, (x, y, z, yaw0 + dyaw), q)

    def walk_to(self, xy: tuple[float, float], carrying: bool) -> None:
        cfg = self.cfg
        x0, y0, _, _ = self.pose
        dist = math.hypot(xy[0] - x0, xy[1] - y0)
        base = CARRY if carrying else STAND
        if dist < 0.05:
            return
        heading = math.atan2(xy[1] - y0, xy[0] - x0)
        self.turn_to(heading, base)
        heading = self.pose[3]
        duration = dist / cfg.walk_speed
        n = max(2, int(math.ceil(duration / cfg.keyframe_dt)))
        for k in range(1, n + 1):
            s = k / n
            phase = 2.0 * math.pi * (s * duration) / cfg.stride_period
            swing = math.sin(phase) if k < n else 0.0
            q = list(base)
            q[_J["l_hip_pitch"]] = 0.35 * swing
            q[_J["r_hip_pitch"]] = -0.35 * swing
            q[_J["l_knee"]] = 0.5 * max(0.0, -swing)
            q[_J["r_knee"]] = 0.5 * max(0.0, swing)
            q[_J["l_shoulder_pitch"]] = -0.3 * swing
            if not carrying:
                q[_J["r_shoulder_pitch"]] = 0.3 * swing
            bob = 0.015 * abs(swing)
            self.key(
                duration / n,
                (x0 + s * (xy[0] - x0), y0 + s * (xy[1] - y0), cfg.pelvis_height - bob, heading),
                tuple(q),
            )


def reach_posture(
    pelvis: tuple[float, float, float, float], target: Vec3, cfg: MotionConfig
) -> tuple[tuple[float, float, float, float], tuple[float, ...]]:
    """Pelvis pose and joints that bring the right palm near ``target`` (sagittal IK)."""
    x, y, _, yaw = pelvis
    forward = (target[0] - x) * math.cos(yaw) + (target[1] - y) * math.sin(yaw)
    forward = max(0.1, forward)
    # squat for low targets (hip flexion theta, knees 2 theta, pelvis drop 0.86 (1 - cos theta))
    # so that a moderate forward lean (0.6 rad) brings the shoulder ~0.5 m above the target
    lean_shoulder = (
        cfg.pelvis_height + cfg.spine_above_pelvis + cfg.shoulder_above_spine * math.cos(0.6)
    )
    drop = float(np.clip(lean_shoulder - (target[2] + 0.5), 0.0, 0.4))
    squat = math.acos(1.0 - drop / 0.86)
    pelvis_z = cfg.pelvis_height - 0.86 * (1.0 - math.cos(squat))
    spine = 0.0
    for spine in np.linspace(0.0, 1.4, 29):
        sx = cfg.shoulder_above_spine * math.sin(spine)
        sz = pelvis_z + cfg.spine_above_pelvis + cfg.shoulder_above_spine * math.cos(spine)
        if math.hypot(forward - sx, target[2] - sz) <= cfg.arm_length:
            break
    sx = cfg.shoulder_above_spine * math.sin(spine)
    sz = pelvis_z + cfg.spine_above_pelvis + cfg.shoulder_above_spine * math.cos(spine)
    arm_angle = math.atan2(forward - sx, sz - target[2])  # from straight down, forward positive
    shoulder = float(np.clip(arm_angle - spine, -1.0, 3.1))
    q = joints(
        spine_pitch=float(spine),
        neck_pitch=0.3,
        r_shoulder_pitch=shoulder,
        r_elbow=0.2,
        r_wrist=0.1,
        l_hip_pitch=squat,
        r_hip_pitch=squat,
        l_knee=2.0 * squat,
        r_knee=2.0 * squat,
    )
    return (x, y, pelvis_z, yaw), q


def _footprint(kind: ObjectKind | None) -> tuple[float, float]:
    if kind is None:
        return 0.05, 0.05
    return kind.size[0] / 2, kind.size[1] / 2


def free_spot(
    catalog: SceneCatalog,
    kinds: dict[str, ObjectKind],
    rec: Receptacle,
    object_id: str,
    near_xy: tuple[float, float],
    rng: np.random.Generator,
    cfg: MotionConfig,
) -> tuple[float, float]:
    """A spot in S for ``object_id`` on ``rec``: clear of the objects already there,
    inside the surface, as close as possible to ``near_xy`` (world; the person)."""
    obj = catalog.object(object_id)
    hx, hy = _footprint(kinds.get(obj.kind))
    others = [
        (o.xy, _footprint(kinds.get(o.kind)))
        for o in catalog.objects
        if o.receptacle == rec.id and o.id != object_id
    ]
    lim_x = rec.extent[0] / 2 - hx - cfg.place_margin
    lim_y = rec.extent[1] / 2 - hy - cfg.place_margin
    if lim_x < 0 or lim_y < 0:
        return 0.0, 0.0
    xs = np.linspace(-lim_x, lim_x, max(2, int(2 * lim_x / 0.03) + 1))
    ys = np.linspace(-lim_y, lim_y, max(2, int(2 * lim_y / 0.03) + 1))
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    gx, gy = gx.ravel(), gy.ravel()
    clear = np.ones(gx.shape, dtype=bool)
    gap = np.full(gx.shape, np.inf)
    for (ox, oy), (ohx, ohy) in others:
        dx = np.abs(gx - ox) - (hx + ohx + cfg.place_margin)
        dy = np.abs(gy - oy) - (hy + ohy + cfg.place_margin)
        clear &= (dx > 0) | (dy > 0)
        gap = np.minimum(gap, np.maximum(dx, dy))
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    px, py = near_xy[0] - rec.center[0], near_xy[1] - rec.center[1]
    nx, ny = c * px + s * py, -s * px + c * py  # the person in S
    dist = np.hypot(gx - nx, gy - ny) + 1e-3 * rng.random(gx.shape)
    if clear.any():
        k = int(np.argmin(np.where(clear, dist, np.inf)))
    else:
        k = int(np.argmax(gap))
    return float(gx[k]), float(gy[k])


def _object_world(catalog: SceneCatalog, kinds: dict[str, ObjectKind], object_id: str) -> Vec3:
    obj = catalog.object(object_id)
    rec = catalog.receptacle(obj.receptacle)
    x, y = surface_point(rec, obj.xy)
    h = kinds[obj.kind].size[2] if obj.kind in kinds else 0.1
    return x, y, rec.center[2] + h / 2


def _activity_cycle(motion: str, phase: float, seated: bool) -> tuple[float, ...]:
    """Joints at a phase (0..1) of one activity cycle."""
    w = math.sin(2.0 * math.pi * phase)
    sit = dict(l_hip_pitch=1.5, r_hip_pitch=1.5, l_knee=1.5, r_knee=1.5) if seated else {}
    table = {
        "read": dict(l_shoulder_pitch=0.9, r_shoulder_pitch=0.9, l_elbow=1.4, r_elbow=1.4,
                     neck_pitch=0.45, r_wrist=0.15 * w),
        "type": dict(l_shoulder_pitch=0.6, r_shoulder_pitch=0.6, l_elbow=1.1, r_elbow=1.1,
                     neck_pitch=0.3, l_wrist=0.2 * w, r_wrist=-0.2 * w),
        "watch": dict(l_shoulder_pitch=0.3, r_shoulder_pitch=0.3, l_elbow=1.0, r_elbow=1.0,
                      spine_pitch=-0.15, neck_pitch=-0.05 * w),
        "brush_teeth": dict(r_shoulder_pitch=0.9, r_shoulder_roll=0.3, r_elbow=2.2,
                            r_wrist=0.3 * w, neck_pitch=0.2),
        "cook": dict(spine_pitch=0.15, r_shoulder_pitch=0.7, l_shoulder_pitch=0.6, r_elbow=1.0,
                     l_elbow=1.0, r_shoulder_roll=0.3 + 0.2 * w, neck_pitch=0.4),
        "stir": dict(spine_pitch=0.15, r_shoulder_pitch=0.7, r_elbow=1.1,
                     r_shoulder_roll=0.3 + 0.25 * w, l_shoulder_pitch=0.4, l_elbow=0.9,
                     neck_pitch=0.4),
        "drink": dict(r_shoulder_pitch=0.5 + 0.3 * max(0.0, w), r_elbow=1.4 + 0.9 * max(0.0, w),
                      neck_pitch=-0.3 * max(0.0, w)),
        "eat": dict(r_shoulder_pitch=0.5 + 0.3 * max(0.0, w), r_elbow=1.3 + 1.0 * max(0.0, w),
                    l_shoulder_pitch=0.4, l_elbow=1.2, neck_pitch=0.3),
        "wipe": dict(spine_pitch=0.4, r_shoulder_pitch=0.9, r_elbow=0.4,
                     r_shoulder_roll=0.35 + 0.3 * w, neck_pitch=0.4),
        "sit": dict(l_shoulder_pitch=0.2, r_shoulder_pitch=0.2, l_elbow=0.8, r_elbow=0.8,
                    neck_pitch=0.05 * w),
        "rest": dict(spine_pitch=-0.3, l_shoulder_pitch=0.1, r_shoulder_pitch=0.1,
                     neck_pitch=-0.1 + 0.05 * w),
        "write": dict(r_shoulder_pitch=0.5, r_elbow=1.4, r_wrist=0.15 * w, l_shoulder_pitch=0.4,
                      l_elbow=1.2, neck_pitch=0.5, spine_pitch=0.2),
        "play": dict(l_shoulder_pitch=0.7, r_shoulder_pitch=0.7, l_elbow=1.2, r_elbow=1.2,
                     l_wrist=0.3 * w, r_wrist=0.3 * w, neck_pitch=0.3),
        "stretch": dict(l_shoulder_pitch=1.5 + 1.3 * max(0.0, w),
                        r_shoulder_pitch=1.5 + 1.3 * max(0.0, w),
                        spine_pitch=0.3 * max(0.0, -w)),
        "exercise": dict(l_shoulder_pitch=1.4, r_shoulder_pitch=1.4),
        "wash": dict(spine_pitch=0.25, l_shoulder_pitch=0.7, r_shoulder_pitch=0.7, l_elbow=1.2,
                     r_elbow=1.2, l_wrist=0.3 * w, r_wrist=-0.3 * w, neck_pitch=0.4),
        "fold": dict(spine_pitch=0.3, l_shoulder_pitch=0.8, r_shoulder_pitch=0.8,
                     l_elbow=0.6 + 0.4 * w, r_elbow=0.6 + 0.4 * w, neck_pitch=0.4),
        "water": dict(r_shoulder_pitch=0.8, r_elbow=0.5, r_wrist=0.4 + 0.3 * w),
        "call": dict(r_shoulder_pitch=0.6, r_shoulder_roll=0.4, r_elbow=2.4, neck_pitch=0.1 * w),
        "groom": dict(l_shoulder_pitch=1.4, r_shoulder_pitch=1.4, l_elbow=2.0, r_elbow=2.0,
                      r_wrist=0.3 * w),
    }  # fmt: skip
    angles = dict(table.get(motion, table["sit"]))
    angles.update({k: v for k, v in sit.items() if k not in angles})
    if motion == "exercise":  # squats
        depth = 0.6 * max(0.0, w)
        angles.update(l_hip_pitch=depth, r_hip_pitch=depth, l_knee=2 * depth, r_knee=2 * depth,
                      spine_pitch=0.3 * depth)  # fmt: skip
    return joints(**angles)


def _squat_height(q: tuple[float, ...], cfg: MotionConfig) -> float:
    hip = q[_J["l_hip_pitch"]]
    return cfg.pelvis_height - 0.86 * (1.0 - math.cos(hip))


def _pick(b: _ClipBuilder, target: Vec3, cfg: MotionConfig) -> float:
    """Reach to ``target`` and grasp; returns the grasp time. Ends in CARRY."""
    pelvis, q = reach_posture(b.pose, target, cfg)
    b.key(cfg.reach_time, pelvis, q)
    b.key(cfg.grasp_time, pelvis, q)
    grasp = b.t
    x, y, _, yaw = pelvis
    b.key(cfg.retract_time, (x, y, cfg.pelvis_height, yaw), CARRY)
    return grasp


def _place(b: _ClipBuilder, target: Vec3, cfg: MotionConfig) -> float:
    pelvis, q = reach_posture(b.pose, target, cfg)
    b.key(cfg.reach_time, pelvis, q)
    release = b.t
    b.key(cfg.grasp_time, pelvis, q)
    x, y, _, yaw = pelvis
    b.key(cfg.retract_time, (x, y, cfg.pelvis_height, yaw), STAND)
    return release


def clip_for_task(
    task: Task,
    catalog: SceneCatalog,
    kinds: dict[str, ObjectKind],
    start_xy_yaw: tuple[float, float, float],
    seed: int,
    config: MotionConfig | None = None,
) -> MotionClip:
    """The clip of the person performing ``task`` from ``start_xy_yaw``.

    pick_place: walk to the object, pick it, carry it, place it on the target
    receptacle. activity: fetch the helpful object, do ``task.motion`` at the
    receptacle (seated on sofas and beds, on a virtual chair at desks and
    tables for seated motions, standing otherwise), set the object down there.
    """
    cfg = config or MotionConfig()
    rng = np.random.default_rng([int(seed) % 2**64, 7])
    obj = catalog.object(task.object_id)
    source = catalog.receptacle(obj.receptacle)
    target = catalog.receptacle(task.receptacle)
    b = _ClipBuilder(start_xy_yaw, cfg)

    # 1. fetch the object
    sx, sy, syaw = standoff_pose(catalog, source, start_xy_yaw[:2], cfg)
    b.walk_to((sx, sy), carrying=False)
    b.turn_to(syaw, STAND)
    pick_time = _pick(b, _object_world(catalog, kinds, obj.id), cfg)

    # 2. go to the target receptacle
    tx, ty, tyaw = standoff_pose(catalog, target, (sx, sy), cfg)
    b.walk_to((tx, ty), carrying=True)
    b.turn_to(tyaw, CARRY)

    # 3. (activity) do the motion there
    if task.kind == "activity" and task.motion:
        _do_activity(b, task.motion, target, (tx, ty, tyaw), cfg)

    # 4. set the object down at a free spot
    u, v = free_spot(catalog, kinds, target, obj.id, (tx, ty), rng, cfg)
    px, py = surface_point(target, (u, v))
    height = kinds[obj.kind].size[2] if obj.kind in kinds else 0.1
    place_time = _place(b, (px, py, target.center[2] + height / 2), cfg)
    b.hold(0.3)
    return MotionClip(
        name=task.motion if task.kind == "activity" and task.motion else "pick_place",
        times=tuple(b.times),
        pelvis=tuple(b.pelvis),
        joints=tuple(b.joints),
        object_id=obj.id,
        pick_time=pick_time,
        place_time=place_time,
        place_position=(px, py, target.center[2]),
        place_yaw=float(target.yaw),
    )


def _do_activity(
    b: _ClipBuilder,
    motion: str,
    rec: Receptacle,
    standoff: tuple[float, float, float],
    cfg: MotionConfig,
) -> None:
    tx, ty, _ = standoff
    tyaw = b.pose[3]  # continuous yaw (already turned to face the receptacle)
    seat = rec.kind in SEAT_KINDS
    seated = (motion in SITTING_MOTIONS and motion != "drink") or (motion == "drink" and seat)
    if seated and seat:  # sit 0.2 m inside the front edge, facing away from the centre
        out = _wrap(tyaw + math.pi)
        dx, dy = tx - rec.center[0], ty - rec.center[1]
        length = math.hypot(dx, dy)
        inset = max(0.0, length - cfg.standoff - 0.2) / length if length > 1e-9 else 0.0
        x, y = rec.center[0] + dx * inset, rec.center[1] + dy * inset
        b.turn_to(out, CARRY)
        out = b.pose[3]
        pelvis_z = rec.center[2] + 0.08
        b.key(cfg.sit_time, (x, y, pelvis_z, out), _activity_cycle("sit", 0.0, True))
        pose = (x, y, pelvis_z, out)
    elif seated:  # a virtual chair in front of a desk or table
        pelvis_z = cfg.chair_height + 0.05
        pose = (tx, ty, pelvis_z, tyaw)
        b.key(cfg.sit_time, pose, _activity_cycle("sit", 0.0, True))
    else:
        pose = (tx, ty, cfg.pelvis_height, tyaw)
    n_cycles = max(1, int(round(cfg.activity_time / cfg.activity_period)))
    steps = 4
    for _cycle in range(n_cycles):
        for k in range(1, steps + 1):
            q = _activity_cycle(motion, k / steps, seated)
            z = pose[2] if seated else _squat_height(q, cfg)
            b.key(cfg.activity_period / steps, (pose[0], pose[1], z, pose[3]), q)
    if seated:
        b.key(cfg.sit_time, (tx, ty, cfg.pelvis_height, tyaw), CARRY)
    else:
        b.key(0.3, (tx, ty, cfg.pelvis_height, tyaw), CARRY)


def clip_end_pose(clip: MotionClip) -> tuple[float, float, float]:
    """Where the person stands after ``clip``: (x, y, yaw)."""
    x, y, _, yaw = clip.pelvis[-1]
    return x, y, yaw
