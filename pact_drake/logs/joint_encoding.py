"""``foxglove.JointStates`` serialised straight from arrays, for the joint-state streams.

``/joint_states`` and ``/person/joint_states`` are written ten times a simulated
second. Building each message joint by joint in Python (:func:`mcap_log.joint_states`)
costs about 0.04-0.07 ms; :class:`JointStatesEncoder` writes the same bytes from a
numpy array: the joint names are fixed per encoder, so each joint's name bytes are
built once, and a tick packs the numbers into a preset record. ``position`` and
``velocity`` are optional fields (explicit presence), so every number is written,
zeros too, as the message-by-message path writes them: the bytes are the same.

Field numbers are read from the schemas' descriptors, not written out here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from foxglove_schemas_protobuf.JointState_pb2 import JointState
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates

from pact_drake.logs.tf_encoding import (
    _FIXED64,
    _LEN,
    _key,
    _length_delimited,
    _number,
    _varint,
    encoded_timestamp,
)

_JOINT_KEY = _key(_number(JointStates, "joints"), _LEN)
_TIMESTAMP_FIELD = _number(JointStates, "timestamp")
_NAME_FIELD = _number(JointState, "name")
_POSITION_KEY = _key(_number(JointState, "position"), _FIXED64)
_VELOCITY_KEY = _key(_number(JointState, "velocity"), _FIXED64)
assert len(_POSITION_KEY) == len(_VELOCITY_KEY) == 1  # fields 1-15


class JointStatesEncoder:
    """Serialised ``JointStates`` of fixed joint ``names``, with or without velocities."""

    def __init__(self, names: Sequence[str], with_velocities: bool) -> None:
        self.names = tuple(names)
        self.with_velocities = with_velocities
        fields = [("position_key", "u1"), ("position", "<f8")]
        if with_velocities:
            fields += [("velocity_key", "u1"), ("velocity", "<f8")]
        self._layout = np.dtype(fields)
        self._record = np.zeros(len(self.names), self._layout)
        self._record["position_key"] = _POSITION_KEY[0]
        if with_velocities:
            self._record["velocity_key"] = _VELOCITY_KEY[0]
        size = self._layout.itemsize
        self._heads = []  # each joint's key, length and name
        for name in self.names:
            name_bytes = _length_delimited(_NAME_FIELD, name.encode())
            self._heads.append(_JOINT_KEY + _varint(len(name_bytes) + size) + name_bytes)

    def encode(self, positions, velocities, log_time_ns: int) -> bytes:
        """The wire bytes of the message (``velocities`` None for an encoder without)."""
        n = len(self.names)
        record = self._record
        record["position"] = np.asarray(positions, float)[:n]
        if self.with_velocities:
            record["velocity"] = np.asarray(velocities, float)[:n]
        numbers = record.tobytes()
        size = self._layout.itemsize
        stamp = encoded_timestamp(_TIMESTAMP_FIELD, log_time_ns)
        parts = [stamp]
        for i, head in enumerate(self._heads):
            parts += (head, numbers[i * size:(i + 1) * size])
        return b"".join(parts)

__all__ = ["JointStatesEncoder"]
