"""MCAP logging for Foxglove: the writer, the simulated clock, topics and messages.

One MCAP file per episode holds protobuf channels with Foxglove schemas
(``foxglove.FrameTransforms`` on ``/tf``, ``foxglove.SceneUpdate`` on
``/scene`` and ``/plan/*``, ``foxglove.JointStates`` on ``/joint_states`` and
``/person/joint_states``) and JSON channels (``jsonschema`` schemas) for the
protocol's events (``/pact/*``) and the plans' knot points (``/plan/knots``).

Timestamps are SIMULATION time (:class:`SimClock`): the episode's start
(``McapConfig.epoch_ns``) + the step's day and hour + the station time elapsed
since the step began. Foxglove then shows day 2, 14:00 as such.

Crash safety: chunks are small (``chunk_size``) and :meth:`McapLog.flush`
closes the open chunk and flushes the file (mcap's public ``Writer.flush()``), so
a killed process leaves a file that a streaming reader reads up to its last whole
chunk (the summary section is only written by :meth:`McapLog.close`).

This module imports no Drake: poses are given as (translation xyz, quaternion
wxyz) pairs (:data:`Pose`).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from importlib import metadata as _metadata
from pathlib import Path
from typing import Any

from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.JointState_pb2 import JointState
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
from foxglove_schemas_protobuf.Point3_pb2 import Point3
from foxglove_schemas_protobuf.Pose_pb2 import Pose as PosePb
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter
from mcap_protobuf.schema import register_schema

from pact_drake.world import to_jsonable

# (translation (x, y, z), quaternion (w, x, y, z)) of a frame in its parent.
Pose = tuple[Sequence[float], Sequence[float]]
RGBA = tuple[float, float, float, float]

NS_PER_S = 1_000_000_000
WORLD_FRAME = "world"


class Topics:
    """The MCAP topics pact-drake writes."""

    TF = "/tf"  # foxglove.FrameTransforms: every moving body, the person's links
    TF_STATIC = "/tf_static"  # foxglove.FrameTransforms: welded bodies (at each step start)
    SCENE = "/scene"  # foxglove.SceneUpdate: the geometry of every body and the person
    JOINT_STATES = "/joint_states"  # foxglove.JointStates: the Fetch's q, v
    PERSON_JOINTS = "/person/joint_states"  # foxglove.JointStates: the person's 18-vector pose
    PLAN_EE = "/plan/ee_trace"  # foxglove.SceneUpdate: grasp-frame trace of each trajectory
    PLAN_BASE = "/plan/base_path"  # foxglove.SceneUpdate: base path (x, y) of each trajectory
    PLAN_FRAMES = "/plan/frames"  # foxglove.SceneUpdate: goal / grasp frames as triads
    PLAN_KNOTS = "/plan/knots"  # JSON: the path waypoints and the retimed knot points
    STEP = "/pact/step"  # JSON: step start / end (day, hour, budget, timings, errors)
    NEED = "/pact/need"  # JSON, ground_truth: the person's latent need
    OBSERVATION = "/pact/observation"  # JSON: what the robot saw
    INTENT_STAGE = "/pact/intent_stage"  # JSON: candidates, scores, ask decision, Q and A
    TASK_STAGE = "/pact/task_stage"  # JSON: same for the task stage
    QUESTION = "/pact/question"  # JSON: each question asked
    ANSWER = "/pact/answer"  # JSON: each answer received
    ASSISTANCE = "/pact/assistance"  # JSON: the goals sent to the executor
    OUTCOME = "/pact/outcome"  # JSON: per goal success / reason / final pose
    FEEDBACK = "/pact/feedback"  # JSON: the judge's verdict
    ERROR = "/pact/error"  # JSON: errors caught during the step
    CAMERA_IMAGE = "/camera/head/image"  # foxglove.CompressedImage: head camera keyframes (PNG)
    CAMERA_CALIBRATION = "/camera/head/calibration"  # foxglove.CameraCalibration


@dataclass
class McapConfig:
    """How the MCAP log is written.

    Attributes:
        tf_period_s: simulated seconds between ``/tf`` messages (0.1: 10 Hz).
        joint_period_s: simulated seconds between ``/joint_states`` messages.
        chunk_size: bytes of messages per chunk before it is closed (small: a killed
            run loses at most the open chunk).
        compression: ``zstd``, ``lz4`` or ``none``.
        epoch_ns: simulated start of the episode (day 0, 00:00) in Unix nanoseconds
            (default 2026-01-05 00:00 UTC, a Monday).
        fsync: also fsync the file at every :meth:`McapLog.flush`.
        log_person: stream the person's links on ``/tf`` and pose on
            ``/person/joint_states``.
        plan_sample_s: spacing of the samples taken along a trajectory for its trace.
    """

    tf_period_s: float = 0.1
    joint_period_s: float = 0.1
    chunk_size: int = 64 * 1024
    compression: str = "zstd"
    epoch_ns: int = 1_767_571_200 * NS_PER_S
    fsync: bool = False
    log_person: bool = True
    plan_sample_s: float = 0.05


class SimClock:
    """Simulated time in nanoseconds: epoch + day + hour + station time since the step began.

    ``start_step(day, hour, station_time)`` anchors the clock at a step;
    ``ns(station_time)`` converts a station time within it. Before any step the
    clock reads the epoch plus the station time.
    """

    def __init__(self, epoch_ns: int) -> None:
        self.epoch_ns = int(epoch_ns)
        self.day = 0
        self.hour = 0
        self.station_t0 = 0.0
        self._last_ns = self.epoch_ns

    def start_step(self, day: int, hour: int, station_time: float = 0.0) -> None:
        self.day, self.hour, self.station_t0 = int(day), int(hour), float(station_time)

    def step_start_ns(self) -> int:
        return self.epoch_ns + (self.day * 24 + self.hour) * 3600 * NS_PER_S

    def ns(self, station_time: float | None = None) -> int:
        """Log time of ``station_time`` (default: the latest time seen)."""
        if station_time is None:
            return self._last_ns
        offset = max(float(station_time) - self.station_t0, 0.0)
        t = self.step_start_ns() + int(round(offset * NS_PER_S))
        self._last_ns = max(self._last_ns, t)
        return t


# --------------------------------------------------------------------------
# Message builders (Foxglove schemas)
# --------------------------------------------------------------------------


def timestamp(log_time_ns: int) -> Timestamp:
    ts = Timestamp()
    ts.seconds, ts.nanos = divmod(int(log_time_ns), NS_PER_S)
    return ts


def _pose_pb(pose: Pose) -> PosePb:
    (x, y, z), (w, qx, qy, qz) = pose
    return PosePb(position=Vector3(x=float(x), y=float(y), z=float(z)),
                  orientation=Quaternion(x=float(qx), y=float(qy), z=float(qz), w=float(w)))


def _color(rgba: Sequence[float]) -> Color:
    r, g, b, a = (list(rgba) + [1.0])[:4]
    return Color(r=float(r), g=float(g), b=float(b), a=float(a))


def frame_transforms(poses: Mapping[str, Pose], log_time_ns: int,
                     parent: str = WORLD_FRAME) -> FrameTransforms:
    """One ``foxglove.FrameTransforms`` with the pose of every child frame in ``parent``."""
    return frame_transforms_arrays(list(poses), [p for p, _ in poses.values()],
                                   [q for _, q in poses.values()], log_time_ns, parent)


def frame_transforms_arrays(children: Sequence[str], translations, quaternions_wxyz,
                            log_time_ns: int, parent: str = WORLD_FRAME) -> FrameTransforms:
    """Same as :func:`frame_transforms` from (n, 3) translations and (n, 4) quaternions."""
    seconds, nanos = divmod(int(log_time_ns), NS_PER_S)
    msg = FrameTransforms()
    for child, (x, y, z), (w, qx, qy, qz) in zip(children, translations, quaternions_wxyz,
                                                 strict=True):
        tf = msg.transforms.add()  # field by field: much faster than nested constructors
        tf.timestamp.seconds, tf.timestamp.nanos = seconds, nanos
        tf.parent_frame_id, tf.child_frame_id = parent, child
        tr, rot = tf.translation, tf.rotation
        tr.x, tr.y, tr.z = float(x), float(y), float(z)
        rot.x, rot.y, rot.z, rot.w = float(qx), float(qy), float(qz), float(w)
    return msg


def compressed_image(png: bytes, frame_id: str, log_time_ns: int) -> CompressedImage:
    """A ``foxglove.CompressedImage`` holding PNG bytes."""
    return CompressedImage(timestamp=timestamp(log_time_ns), frame_id=frame_id, data=png,
                           format="png")


def camera_calibration(K: Sequence[Sequence[float]], width: int, height: int, frame_id: str,
                       log_time_ns: int) -> CameraCalibration:
    """A ``foxglove.CameraCalibration`` of an undistorted pinhole camera with matrix K."""
    k = [float(x) for row in K for x in row]
    P = [k[0], k[1], k[2], 0.0, k[3], k[4], k[5], 0.0, k[6], k[7], k[8], 0.0]
    return CameraCalibration(timestamp=timestamp(log_time_ns), frame_id=frame_id,
                             width=int(width), height=int(height), distortion_model="plumb_bob",
                             D=[0.0] * 5, K=k, R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], P=P)


def joint_states(names: Sequence[str], positions: Sequence[float],
                 velocities: Sequence[float] | None, log_time_ns: int) -> JointStates:
    """A ``foxglove.JointStates`` (velocities may be None)."""
    msg = JointStates(timestamp=timestamp(log_time_ns))
    for i, name in enumerate(names):
        js = JointState(name=name, position=float(positions[i]))
        if velocities is not None:
            js.velocity = float(velocities[i])
        msg.joints.append(js)
    return msg


@dataclass(frozen=True)
class Primitive:
    """One geometry of an entity, in the entity's frame: shape box | cylinder | sphere
    (``size``: box extents; cylinder diameter, diameter, length; sphere diameters)."""

    shape: str
    size: tuple[float, float, float]
    pose: Pose
    rgba: RGBA


def scene_entity(entity_id: str, frame_id: str, primitives: Iterable[Primitive],
                 log_time_ns: int, metadata: Mapping[str, str] | None = None) -> SceneEntity:
    """A frame-locked ``foxglove.SceneEntity`` made of cubes, cylinders and spheres."""
    entity = SceneEntity(timestamp=timestamp(log_time_ns), frame_id=frame_id, id=entity_id,
                         frame_locked=True)
    for key, value in (metadata or {}).items():
        kv = entity.metadata.add()
        kv.key, kv.value = str(key), str(value)
    for p in primitives:
        sx, sy, sz = (float(s) for s in p.size)
        size = Vector3(x=sx, y=sy, z=sz)
        if p.shape == "box":
            entity.cubes.append(CubePrimitive(pose=_pose_pb(p.pose), size=size,
                                              color=_color(p.rgba)))
        elif p.shape == "cylinder":
            entity.cylinders.append(CylinderPrimitive(pose=_pose_pb(p.pose), size=size,
                                                      bottom_scale=1.0, top_scale=1.0,
                                                      color=_color(p.rgba)))
        elif p.shape == "sphere":
            entity.spheres.append(SpherePrimitive(pose=_pose_pb(p.pose), size=size,
                                                  color=_color(p.rgba)))
        else:
            raise ValueError(f"entity '{entity_id}': unsupported primitive shape '{p.shape}'")
    return entity


def line_entity(entity_id: str, points: Sequence[Sequence[float]], rgba: Sequence[float],
                log_time_ns: int, *, thickness: float = 0.01, frame_id: str = WORLD_FRAME,
                segments: bool = False, colors: Sequence[Sequence[float]] | None = None,
                metadata: Mapping[str, str] | None = None) -> SceneEntity:
    """An entity with one line strip (or line list when ``segments``) through ``points``."""
    entity = SceneEntity(timestamp=timestamp(log_time_ns), frame_id=frame_id, id=entity_id)
    for key, value in (metadata or {}).items():
        kv = entity.metadata.add()
        kv.key, kv.value = str(key), str(value)
    line = LinePrimitive(
        type=LinePrimitive.LINE_LIST if segments else LinePrimitive.LINE_STRIP,
        pose=_pose_pb(((0, 0, 0), (1, 0, 0, 0))), thickness=thickness,
        scale_invariant=False, color=_color(rgba))
    for x, y, z in points:
        line.points.append(Point3(x=float(x), y=float(y), z=float(z)))
    for c in colors or ():
        line.colors.append(_color(c))
    entity.lines.append(line)
    return entity


def triad_entity(entity_id: str, pose: Pose, log_time_ns: int, *, length: float = 0.12,
                 thickness: float = 0.008) -> SceneEntity:
    """A frame drawn as three red/green/blue axis segments at ``pose`` (in world)."""
    (x, y, z), (w, qx, qy, qz) = pose
    # Rotation matrix columns of the quaternion: the frame's axes in world.
    R = (
        (1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + w * qz), 2 * (qx * qz - w * qy)),
        (2 * (qx * qy - w * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + w * qx)),
        (2 * (qx * qz + w * qy), 2 * (qy * qz - w * qx), 1 - 2 * (qx * qx + qy * qy)),
    )
    origin = (float(x), float(y), float(z))
    points, colors = [], []
    for axis, rgba in zip(R, ((1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1)), strict=True):
        tip = tuple(o + length * a for o, a in zip(origin, axis, strict=True))
        points += [origin, tip]
        colors += [rgba, rgba]
    return line_entity(entity_id, points, (1, 1, 1, 1), log_time_ns, thickness=thickness,
                       segments=True, colors=colors)


def scene_update(entities: Iterable[SceneEntity]) -> SceneUpdate:
    msg = SceneUpdate()
    msg.entities.extend(entities)
    return msg


# --------------------------------------------------------------------------
# Metadata
# --------------------------------------------------------------------------

VERSIONED_PACKAGES = ("drake", "ompl", "toppra", "torch", "pact-drake", "mcap",
                      "mcap-protobuf-support", "foxglove-schemas-protobuf")


def package_versions(packages: Iterable[str] = VERSIONED_PACKAGES) -> dict[str, str]:
    """Installed version of each package ("not installed" when absent)."""
    out = {}
    for name in packages:
        try:
            out[name] = _metadata.version(name)
        except _metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


# --------------------------------------------------------------------------
# The writer
# --------------------------------------------------------------------------

_JSON_SCHEMA = json.dumps({"type": "object"}).encode()
_COMPRESSION = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}


class McapLogError(RuntimeError):
    """Bad use of the log (writing after close, a topic changing type)."""


class McapLog:
    """An MCAP file of Foxglove protobuf channels and JSON event channels.

    Protobuf schemas are registered through ``mcap_protobuf.schema.register_schema``
    (a FileDescriptorSet per message type). A JSON topic gets the ``jsonschema`` schema
    ``json_schemas`` gives it (topic -> (name, encoded schema), e.g.
    :func:`pact_drake.logs.event_schemas.schema_for`), else an open object schema.
    ``flush()`` ends the open chunk and flushes the file.
    """

    def __init__(self, path: str | Path, config: McapConfig | None = None, *,
                 json_schemas: Callable[[str], tuple[str, bytes]] | None = None) -> None:
        self.config = config or McapConfig()
        if self.config.compression not in _COMPRESSION:
            raise ValueError(f"McapConfig.compression '{self.config.compression}' is not one of "
                             f"{sorted(_COMPRESSION)}")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")  # noqa: SIM115 (closed in close())
        self._writer = McapWriter(self._file, chunk_size=self.config.chunk_size,
                                  compression=_COMPRESSION[self.config.compression])
        self._writer.start(profile="", library="pact-drake mcap_log")
        self._channels: dict[str, tuple[int, str]] = {}  # topic -> (channel id, type name)
        self._proto_schemas: dict[str, int] = {}
        self._json_schemas = json_schemas
        self._json_schema_ids: dict[str, int] = {}  # schema name -> id
        self._sequence: dict[str, int] = {}
        self.messages = 0
        self.closed = False

    # --- channels ---------------------------------------------------------
    def _channel(self, topic: str, type_name: str, make) -> int:
        known = self._channels.get(topic)
        if known is not None:
            if known[1] != type_name:
                raise McapLogError(f"{self.path}: topic '{topic}' carries {known[1]}, "
                                   f"cannot write a {type_name}")
            return known[0]
        channel_id = make()
        self._channels[topic] = (channel_id, type_name)
        return channel_id

    def _proto_channel(self, topic: str, message: Any) -> int:
        cls = type(message)
        name = cls.DESCRIPTOR.full_name

        def make() -> int:
            if name not in self._proto_schemas:
                self._proto_schemas[name] = register_schema(self._writer, cls)
            return self._writer.register_channel(topic=topic,
                                                 message_encoding=MessageEncoding.Protobuf,
                                                 schema_id=self._proto_schemas[name])

        return self._channel(topic, name, make)

    def _json_channel(self, topic: str) -> int:
        def make() -> int:
            name, data = (self._json_schemas(topic) if self._json_schemas is not None
                          else ("pact.Event", _JSON_SCHEMA))
            if name not in self._json_schema_ids:
                self._json_schema_ids[name] = self._writer.register_schema(
                    name=name, encoding=SchemaEncoding.JSONSchema, data=data)
            return self._writer.register_channel(topic=topic,
                                                 message_encoding=MessageEncoding.JSON,
                                                 schema_id=self._json_schema_ids[name])

        return self._channel(topic, "json", make)

    def _add(self, topic: str, channel_id: int, data: bytes, log_time_ns: int) -> None:
        if self.closed:
            raise McapLogError(f"{self.path}: write to '{topic}' after close()")
        seq = self._sequence.get(topic, 0)
        self._sequence[topic] = seq + 1
        self._writer.add_message(channel_id=channel_id, log_time=int(log_time_ns),
                                 publish_time=int(log_time_ns), data=data, sequence=seq)
        self.messages += 1

    # --- writing ----------------------------------------------------------
    def write_proto(self, topic: str, message: Any, log_time_ns: int) -> None:
        """Write a protobuf message (a Foxglove schema) on ``topic``."""
        self._add(topic, self._proto_channel(topic, message), message.SerializeToString(),
                  log_time_ns)

    def write_serialized(self, topic: str, message_type: type, data: bytes,
                         log_time_ns: int) -> None:
        """Write ``data``, an already serialised ``message_type`` (a Foxglove schema), on
        ``topic`` (pact_drake.logs.tf_encoding builds ``/tf`` this way)."""
        self._add(topic, self._proto_channel(topic, message_type()), data, log_time_ns)

    def write_json(self, topic: str, payload: Any, log_time_ns: int) -> None:
        """Write ``payload`` (dataclasses allowed: world.to_jsonable) as JSON on ``topic``.

        NaN and infinities become ``null`` (JSON has no such numbers; Foxglove's parser
        rejects them)."""
        data = json.dumps(_finite(to_jsonable(payload)), sort_keys=True, allow_nan=False,
                          default=_json_default)
        self._add(topic, self._json_channel(topic), data.encode(), log_time_ns)

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """A metadata record (values converted to strings; non-strings as JSON)."""
        self._writer.add_metadata(name, {str(k): v if isinstance(v, str) else
                                         json.dumps(to_jsonable(v), default=_json_default)
                                         for k, v in data.items()})

    def flush(self) -> None:
        """End the open chunk and push everything to the file."""
        if self.closed:
            return
        self._writer.flush()  # mcap >= 1.5: ends the open chunk, flushes the stream
        if self.config.fsync:
            os.fsync(self._file.fileno())

    def bytes_written(self) -> int:
        return self._file.tell() if not self.closed else self.path.stat().st_size

    def close(self) -> None:
        """Write the summary section and the footer; the file is complete."""
        if self.closed:
            return
        self._writer.finish()
        self._file.flush()
        self._file.close()
        self.closed = True

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _finite(obj: Any) -> Any:
    """``obj`` with every non-finite float (also numpy's) replaced by None."""
    if isinstance(obj, float) or (hasattr(obj, "dtype") and getattr(obj, "ndim", 1) == 0):
        value = float(obj) if hasattr(obj, "dtype") and obj.dtype.kind == "f" else obj
        return None if isinstance(value, float) and not math.isfinite(value) else value
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if hasattr(obj, "tolist"):
        return _finite(obj.tolist())
    return obj


def _json_default(obj: Any) -> Any:
    """numpy scalars and arrays, paths, anything else as its repr."""
    if hasattr(obj, "tolist"):
        return _finite(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    return repr(obj)


def wall_ns() -> int:
    """Wall-clock nanoseconds (for metadata only: messages carry simulated time)."""
    return time.time_ns()


__all__ = [
    "McapConfig",
    "McapLog",
    "McapLogError",
    "Primitive",
    "SimClock",
    "Topics",
    "frame_transforms",
    "frame_transforms_arrays",
    "joint_states",
    "line_entity",
    "package_versions",
    "scene_entity",
    "scene_update",
    "triad_entity",
]
