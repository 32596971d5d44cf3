"""The shared vocabulary of pact-drake: plain dataclasses, no Drake import.

Everything that crosses a layer boundary (human/ <-> pact_drake <-> reasoning/)
is one of these types. Poses are in the world frame W, metres and radians.

Monogram notation: ``p_WO`` is the position of object O in world W.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


class CollaborationType(IntEnum):
    """PACT collaboration types."""

    PICK_PLACE = 1  # three pick-and-place tasks; first-task video + text
    FREE_FORM = 2  # five free-form activities; first-task video only


class Stage:
    """The two ask-or-act stages, in order."""

    INTENT = "intent"
    TASK = "task"
    ALL = ("intent", "task")


# --------------------------------------------------------------------------
# Scene catalog
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Room:
    """A room: an axis-aligned floor-plan box [x_min, x_max] x [y_min, y_max]."""

    id: str
    name: str
    box_min: Vec2
    box_max: Vec2

    def contains(self, xy: Vec2) -> bool:
        return (
            self.box_min[0] <= xy[0] <= self.box_max[0]
            and self.box_min[1] <= xy[1] <= self.box_max[1]
        )


@dataclass(frozen=True)
class Box:
    """A solid box: centre p_WB, full size, yaw about world z."""

    center: Vec3
    size: Vec3
    yaw: float = 0.0


@dataclass(frozen=True)
class Furniture:
    """Static furniture welded to the world, made of boxes."""

    id: str
    name: str
    room: str
    boxes: tuple[Box, ...]
    color: tuple[float, float, float, float] = (0.6, 0.45, 0.3, 1.0)


@dataclass(frozen=True)
class Receptacle:
    """A named horizontal surface objects rest on.

    The surface frame S has its origin at ``center`` (top of the surface),
    z up, rotated by ``yaw``; ``extent`` is its full size along S's x and y.
    ``clearance`` is the free height above it (shelf levels), or None if open.
    """

    id: str
    name: str
    room: str
    furniture: str
    kind: str  # counter, table, shelf, sink, sofa, bed, desk, cabinet, ...
    center: Vec3
    extent: Vec2
    yaw: float = 0.0
    clearance: float | None = None


@dataclass(frozen=True)
class ObjectKind:
    """A kind in the YCB-like object catalog, with true size and mass.

    ``shape`` is box (size = x, y, z), cylinder (size = diameter, diameter,
    height) or sphere (size = d, d, d).
    """

    kind: str
    name: str
    category: str
    shape: str
    size: Vec3
    mass: float
    color: tuple[float, float, float, float] = (0.8, 0.2, 0.2, 1.0)


@dataclass(frozen=True)
class SceneObject:
    """A movable object placed on a receptacle; ``xy`` is its offset in S."""

    id: str
    name: str
    kind: str
    category: str
    receptacle: str
    xy: Vec2 = (0.0, 0.0)
    yaw: float = 0.0
    color: tuple[float, float, float, float] | None = None  # None: the kind's colour

    def matches(self, names: tuple[str, ...]) -> bool:
        """Whether ``names`` lists this object's kind or category."""
        return self.kind in names or self.category in names


@dataclass(frozen=True)
class Wall:
    """A wall segment (a box standing on the floor)."""

    id: str
    box: Box


@dataclass(frozen=True)
class SceneCatalog:
    """The machine-readable catalog of one household scene."""

    name: str
    description: str
    rooms: tuple[Room, ...]
    walls: tuple[Wall, ...]
    furniture: tuple[Furniture, ...]
    receptacles: tuple[Receptacle, ...]
    objects: tuple[SceneObject, ...]
    robot_start: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, yaw
    person_start: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def receptacle(self, receptacle_id: str) -> Receptacle:
        for r in self.receptacles:
            if r.id == receptacle_id:
                return r
        raise KeyError(f"scene '{self.name}' has no receptacle '{receptacle_id}'")

    def object(self, object_id: str) -> SceneObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(f"scene '{self.name}' has no object '{object_id}'")

    def room(self, room_id: str) -> Room:
        for r in self.rooms:
            if r.id == room_id:
                return r
        raise KeyError(f"scene '{self.name}' has no room '{room_id}'")

    def room_text(self, room_id: str) -> str:
        """``"<id> <name>"`` of a room in lower case; the id alone if the scene lacks it."""
        try:
            room = self.room(room_id)
        except KeyError:
            return room_id.lower()
        return f"{room.id} {room.name}".lower()

    def in_rooms(self, receptacle: Receptacle, rooms: tuple[str, ...]) -> bool:
        """Whether ``receptacle`` is in one of ``rooms``: each a case-insensitive part of
        its room's id or name; any room when ``rooms`` is empty."""
        if not rooms:
            return True
        text = self.room_text(receptacle.room)
        return any(r.lower() in text for r in rooms)

    def room_at(self, xy: Vec2) -> Room | None:
        for r in self.rooms:
            if r.contains(xy):
                return r
        return None


# --------------------------------------------------------------------------
# Needs (latent, human side) and what the robot can see of them
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Intent:
    """A high-level intent from the vocabulary (``id``) with its text."""

    id: str
    text: str


@dataclass(frozen=True)
class Task:
    """One task of a need.

    Type 1 (``kind="pick_place"``): move ``object_id`` from ``source`` to
    ``receptacle``. Type 2 (``kind="activity"``): a ``motion`` at the static
    ``receptacle`` (e.g. read on the sofa) for which ``object_id`` is the
    helpful object the robot should bring.
    """

    kind: str
    text: str
    object_id: str
    object_kind: str
    object_category: str
    receptacle: str
    source: str | None = None
    motion: str | None = None


@dataclass(frozen=True)
class Need:
    """The person's latent need at one step. Never shown to reasoning/."""

    intent: Intent
    tasks: tuple[Task, ...]
    collaboration: CollaborationType


@dataclass(frozen=True)
class Observation:
    """What the robot sees of the first task, plus the temporal context.

    For Type 1, ``task_text`` describes the first task; for Type 2 it is None
    (video only). ``activity``, ``moved_object`` etc. are what the robot's perception
    (head camera, pose tracker, activity recogniser) reads off the first task; any of
    them can be wrong, and ``activity`` is "unknown" when the person was not seen.
    """

    day: int
    hour: int
    scene: str
    collaboration: CollaborationType
    person_room: str
    activity: str  # motion name seen: pick_place, read, sit, wipe, ...
    moved_object: str | None  # object id that moved, if any
    moved_from: str | None  # receptacle id
    moved_to: str | None  # receptacle id
    interacted: str | None  # static receptacle the person used
    held_object: str | None  # Type 2: object in the person's hand, if any
    task_text: str | None
    person_xy: Vec2 = (0.0, 0.0)
    scene_objects: tuple[str, ...] = ()  # ids of movable objects visible
    frames: tuple[str, ...] = ()  # paths of camera frames, when rendered
    # The activity recogniser's uncertainty (pact_drake.run.perception): the top label's
    # probability, the top 3 (label, probability), the fraction of camera frames in which
    # the person was visible. None / () when not recognised (e.g. hand-built observations).
    activity_probability: float | None = None
    activity_top3: tuple[tuple[str, float], ...] = ()
    person_visible_fraction: float | None = None


# --------------------------------------------------------------------------
# The animated person
# --------------------------------------------------------------------------

# The humanoid's revolute joints, in the order MotionClip.joints uses. The
# pelvis is a floating base whose pose the clip sets directly.
HUMANOID_JOINTS: tuple[str, ...] = (
    "spine_pitch",
    "neck_pitch",
    "l_shoulder_pitch",
    "l_shoulder_roll",
    "l_elbow",
    "l_wrist",
    "r_shoulder_pitch",
    "r_shoulder_roll",
    "r_elbow",
    "r_wrist",
    "l_hip_pitch",
    "l_knee",
    "r_hip_pitch",
    "r_knee",
)


@dataclass(frozen=True)
class MotionClip:
    """A kinematic clip for the humanoid: keyframes linearly interpolated.

    ``pelvis[k]`` is (x, y, z, yaw) of the pelvis in W at ``times[k]``;
    ``joints[k]`` holds the HUMANOID_JOINTS angles. If ``object_id`` is set,
    the object rides in the right hand from ``pick_time`` to ``place_time``
    and is then set down at ``place_position`` (the bottom centre of the
    object, on the target surface) with ``place_yaw``.
    """

    name: str
    times: tuple[float, ...]
    pelvis: tuple[tuple[float, float, float, float], ...]
    joints: tuple[tuple[float, ...], ...]
    object_id: str | None = None
    pick_time: float | None = None
    place_time: float | None = None
    place_position: Vec3 | None = None
    place_yaw: float = 0.0

    @property
    def duration(self) -> float:
        return self.times[-1] - self.times[0] if self.times else 0.0


# --------------------------------------------------------------------------
# Questions, answers, assistance, outcomes, feedback
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class Question:
    stage: str  # Stage.INTENT or Stage.TASK
    text: str


@dataclass(frozen=True)
class Answer:
    """The person's reply: text plus structured fields.

    ``brief`` and ``declined`` record an impatient person (the conversational
    answer model, :mod:`human.answers`): a shorter answer, or none at all.
    """

    stage: str
    text: str
    intent: Intent | None = None
    tasks: tuple[Task, ...] = ()
    brief: bool = False
    declined: bool = False


@dataclass(frozen=True)
class Goal:
    """One assistance goal: pick ``object_id`` and place it on ``receptacle``,
    or bring it to the person (``kind="bring_to_person"``, receptacle = the
    surface nearest the person where it is handed over)."""

    kind: str  # pick_place | bring_to_person
    object_id: str
    receptacle: str


@dataclass(frozen=True)
class Assistance:
    goals: tuple[Goal, ...]


@dataclass(frozen=True)
class GoalOutcome:
    """The result of one goal, judged from the final state."""

    goal: Goal
    success: bool
    reason: str  # "ok", declined, or no_ik, planning_timeout, collision, slipped, fell, ...
    final_position: Vec3 | None = None
    final_rpy: Vec3 | None = None
    plan_time_s: float = 0.0
    trajectory_duration_s: float = 0.0
    wall_time_s: float = 0.0
    message: str = ""  # what failed, when it failed in planning (names the motion or pose)
    # The feasibility check run before planning (planners.feasibility): "ok", a failure
    # class (closed, above_reach, not_graspable, no_place_area, not_found) when the goal
    # was declined (reason "declined"), "" when not checked; and its reason.
    feasibility: str = ""
    feasibility_reason: str = ""
    # What the planner chose that the goal did not say (e.g. another free spot of the
    # same kind, a standoff taken because the person stood in the way); "" if nothing.
    note: str = ""


@dataclass(frozen=True)
class Outcome:
    fidelity: str  # physics | kinematic | none
    goals: tuple[GoalOutcome, ...]

    @property
    def success_rate(self) -> float:
        if not self.goals:
            return 0.0
        return sum(g.success for g in self.goals) / len(self.goals)


@dataclass(frozen=True)
class Feedback:
    """The judge's verdict on one step (offline labels, not online input)."""

    intent_correct: bool
    task_correct: tuple[bool, ...]  # per predicted task: matches some true task
    task_recall: tuple[bool, ...]  # per true remaining task: covered by a prediction
    assistance_score: float  # A_t in {0, 1}
    intent_ask_needed: bool
    task_ask_needed: bool
    intent_candidate_labels: tuple[bool, ...] = ()
    task_candidate_labels: tuple[bool, ...] = ()
    # A_t the tasks kept before the task question would have scored (= A_t if none asked)
    assistance_before_task_ask: float = 0.0


@dataclass(frozen=True)
class Scored:
    """A candidate (intent or task) with its head score and kept flag."""

    candidate: Any  # Intent or Task
    score: float
    kept: bool


@dataclass(frozen=True)
class StageRecord:
    """One ask-or-act stage of a step."""

    stage: str
    candidates: tuple[Scored, ...]
    asked: bool
    policy_wanted_ask: bool  # what the policy said before the budget
    ask_probability: float | None
    question: Question | None
    answer: Answer | None
    final: tuple[Any, ...]  # final intents or tasks after Infer
    policy_info: dict[str, Any] = field(default_factory=dict)
    # Task stage: the robot's feasibility check of its kept candidates' goals before the
    # ask decision (from its own scene knowledge), one "<object> -> <receptacle>: <reason>"
    # per goal it judged infeasible; () when all were feasible or nothing was checked.
    infeasible: tuple[str, ...] = ()


@dataclass(frozen=True)
class StepRecord:
    """Everything about one hourly step: the unit of logging and metrics.

    ``need`` is ground truth for metrics and logs; the robot never reads it.
    """

    run_id: str
    method: str
    day: int
    hour: int
    step: int
    person: str
    scene: str
    collaboration: CollaborationType
    need: Need
    observation: Observation
    intent_stage: StageRecord
    task_stage: StageRecord
    assistance: Assistance
    outcome: Outcome
    feedback: Feedback
    budget_left: int
    timings: dict[str, float] = field(default_factory=dict)
    errors: tuple[str, ...] = ()
    # The judge's verdict on the sets kept *before* asking (each stage's kept
    # candidates): what the robot would have had without its questions. None
    # when nothing was asked (then it equals ``feedback``).
    feedback_before_ask: Feedback | None = None

    @property
    def questions_asked(self) -> int:
        return int(self.intent_stage.asked) + int(self.task_stage.asked)


def to_jsonable(obj: Any) -> Any:
    """Convert dataclasses (recursively) to JSON-ready dicts/lists."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {"__type__": type(obj).__name__}
        for f in dataclasses.fields(obj):
            out[f.name] = to_jsonable(getattr(obj, f.name))
        return out
    if isinstance(obj, IntEnum):
        return int(obj)
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(x) for x in obj]
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    return obj


_TYPES: dict[str, type] = {}


def _register_types() -> None:
    for name, value in list(globals().items()):
        if isinstance(value, type) and dataclasses.is_dataclass(value):
            _TYPES[name] = value


def from_jsonable(data: Any) -> Any:
    """Inverse of :func:`to_jsonable` (lists become tuples)."""
    if not _TYPES:
        _register_types()
    if isinstance(data, dict) and "__type__" in data:
        cls = _TYPES[data["__type__"]]
        kwargs = {}
        for f in dataclasses.fields(cls):
            if f.name in data:
                kwargs[f.name] = from_jsonable(data[f.name])
        if "collaboration" in kwargs and kwargs["collaboration"] is not None:
            kwargs["collaboration"] = CollaborationType(kwargs["collaboration"])
        return cls(**kwargs)
    if isinstance(data, list):
        return tuple(from_jsonable(x) for x in data)
    if isinstance(data, dict):
        return {k: from_jsonable(v) for k, v in data.items()}
    return data
