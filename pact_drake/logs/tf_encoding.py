"""``foxglove.FrameTransforms`` serialised straight from arrays, for the ``/tf`` stream.

The stream writes the pose of every moving frame (about 85) ten times a simulated
second. Building that message field by field in Python and serialising it costs about
0.5 ms a tick; :class:`FrameTransformsEncoder` writes the same protobuf wire format
from numpy arrays in a small fraction of that. The frame names and the parent are
fixed per encoder, so the message is a template built once per timestamp length; a
tick writes the timestamp and the seven numbers of each frame into it (every number
is written, zeros too, which protobuf parsers read as the same message).

Field numbers are read from the schemas' descriptors, not written out here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp

NS_PER_S = 1_000_000_000
_VARINT, _FIXED64, _LEN = 0, 1, 2


def _number(message, field: str) -> int:
    return message.DESCRIPTOR.fields_by_name[field].number


def _varint(value: int) -> bytes:
    """Protobuf base-128 varint of a non-negative int (a negative one as 10 bytes)."""
    value &= (1 << 64) - 1
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _key(field: int, wire: int) -> bytes:
    return _varint((field << 3) | wire)


def _length_delimited(field: int, payload: bytes) -> bytes:
    return _key(field, _LEN) + _varint(len(payload)) + payload


# One frame's numbers, in wire order: translation (x, y, z), rotation (x, y, z, w).
_TRANSLATION = ("x", "y", "z")
_ROTATION = ("x", "y", "z", "w")


def _numbers_layout() -> tuple[np.dtype, dict[str, int]]:
    """The packed record of a frame's two submessages: keys as bytes, values as doubles."""
    fields: list[tuple[str, str]] = []
    constants: dict[str, int] = {}

    def submessage(name: str, message, names: tuple[str, ...]) -> None:
        head = _key(_number(FrameTransform, name), _LEN) + _varint(9 * len(names))
        for i, byte in enumerate(head):
            fields.append((f"{name}_head{i}", "u1"))
            constants[f"{name}_head{i}"] = byte
        for axis in names:
            key = _key(_number(message, axis), _FIXED64)
            assert len(key) == 1  # fields 1-15
            fields.append((f"{name}_{axis}_key", "u1"))
            constants[f"{name}_{axis}_key"] = key[0]
            fields.append((f"{name}_{axis}", "<f8"))

    submessage("translation", Vector3, _TRANSLATION)
    submessage("rotation", Quaternion, _ROTATION)
    return np.dtype(fields), constants


_LAYOUT, _CONSTANTS = _numbers_layout()
# Keys written on every tick, from the descriptors once.
_TRANSFORM_KEY = _key(_number(FrameTransforms, "transforms"), _LEN)
_TIMESTAMP_FIELD = _number(FrameTransform, "timestamp")
_SECONDS_KEY = _key(_number(Timestamp, "seconds"), _VARINT)
_NANOS_KEY = _key(_number(Timestamp, "nanos"), _VARINT)


class FrameTransformsEncoder:
    """Serialised ``FrameTransforms`` of fixed ``children`` (in ``parent``) from arrays."""

    def __init__(self, children: Sequence[str], parent: str) -> None:
        self.children = tuple(children)
        self.parent = parent
        self._names = [
            _length_delimited(_number(FrameTransform, "parent_frame_id"), parent.encode())
            + _length_delimited(_number(FrameTransform, "child_frame_id"), child.encode())
            for child in self.children
        ]
        # timestamp length -> (the message with blanks, where the stamps and numbers go)
        self._templates: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._record = np.zeros(len(self.children), _LAYOUT)
        for name, value in _CONSTANTS.items():
            self._record[name] = value

    def encode(self, translations, quaternions_wxyz, log_time_ns: int) -> bytes:
        """The wire bytes of the message: (n, 3) translations, (n, 4) wxyz quaternions."""
        p = np.asarray(translations, float).reshape(len(self.children), 3)
        q = np.asarray(quaternions_wxyz, float).reshape(len(self.children), 4)
        record = self._record
        for k, axis in enumerate(_TRANSLATION):
            record[f"translation_{axis}"] = p[:, k]
        for k, axis in enumerate(_ROTATION):  # wire order x, y, z, w; arrays hold w first
            record[f"rotation_{axis}"] = q[:, (k + 1) % 4]
        stamp = encoded_timestamp(_TIMESTAMP_FIELD, log_time_ns)
        template, stamp_at, numbers_at = self._template(len(stamp))
        message = template.copy()
        message[stamp_at] = np.frombuffer(stamp, np.uint8)
        message[numbers_at] = record.view(np.uint8).reshape(len(self.children), -1)
        return message.tobytes()

    def _template(self, stamp_length: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The message's bytes for a timestamp of ``stamp_length`` bytes, with zeros where
        each frame's timestamp and numbers go, and those places ((n, stamp_length) and
        (n, record size) byte indices)."""
        known = self._templates.get(stamp_length)
        if known is not None:
            return known
        size = _LAYOUT.itemsize
        parts, stamp_at, numbers_at, offset = [], [], [], 0
        for names in self._names:
            head = _TRANSFORM_KEY + _varint(stamp_length + len(names) + size)
            offset += len(head)
            stamp_at.append(np.arange(offset, offset + stamp_length))
            offset += stamp_length + len(names)
            numbers_at.append(np.arange(offset, offset + size))
            offset += size
            parts += (head, bytes(stamp_length), names, bytes(size))
        n = len(self._names)
        known = (np.frombuffer(b"".join(parts), np.uint8).copy(),
                 np.array(stamp_at, dtype=np.intp).reshape(n, stamp_length),
                 np.array(numbers_at, dtype=np.intp).reshape(n, size))
        self._templates[stamp_length] = known
        return known


def encoded_timestamp(field: int, log_time_ns: int) -> bytes:
    """A ``google.protobuf.Timestamp`` field (zero seconds or nanos left out, as protobuf
    writes them)."""
    seconds, nanos = divmod(int(log_time_ns), NS_PER_S)
    payload = b""
    if seconds:
        payload += _SECONDS_KEY + _varint(seconds)
    if nanos:
        payload += _NANOS_KEY + _varint(nanos)
    return _length_delimited(field, payload)


__all__ = ["FrameTransformsEncoder", "encoded_timestamp"]
