"""The /tf stream's serialiser: its bytes parse to the message protobuf builds."""

from __future__ import annotations

import numpy as np
import pytest
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

from pact_drake.logs.mcap_log import WORLD_FRAME, frame_transforms_arrays
from pact_drake.logs.tf_encoding import FrameTransformsEncoder

NAMES = ["fetch/base_link", "scene/red_mug", "humanoid/r_hand", "a" * 200]  # a long name too


@pytest.mark.parametrize("t_ns", [0, 7, 999_999_999, 1_000_000_000, 86_400 * 10**9 + 123])
def test_encoded_transforms_parse_to_the_reference_message(t_ns):
    rng = np.random.default_rng(t_ns % 97)
    p = rng.normal(size=(len(NAMES), 3)) * 10
    q = rng.normal(size=(len(NAMES), 4))
    p[0] = 0.0  # zeros, which protobuf's own serialiser leaves out
    q[1, 2] = -0.0
    encoder = FrameTransformsEncoder(NAMES, WORLD_FRAME)
    parsed = FrameTransforms.FromString(encoder.encode(p, q, t_ns))
    reference = frame_transforms_arrays(NAMES, p, q, t_ns)
    assert parsed == reference
    got = np.array([[tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z]
                    for tf in parsed.transforms])
    assert np.array_equal(got, q)  # every bit of every number
    assert [tf.child_frame_id for tf in parsed.transforms] == NAMES
    assert {(tf.timestamp.seconds, tf.timestamp.nanos) for tf in parsed.transforms} == {
        divmod(t_ns, 10**9)}


def test_a_changed_number_changes_the_parsed_message():
    # Positive control: the comparison above can fail.
    p, q = np.ones((len(NAMES), 3)), np.tile([1.0, 0, 0, 0], (len(NAMES), 1))
    encoder = FrameTransformsEncoder(NAMES, WORLD_FRAME)
    moved = p.copy()
    moved[2, 1] += 1e-12
    assert (FrameTransforms.FromString(encoder.encode(moved, q, 5))
            != frame_transforms_arrays(NAMES, p, q, 5))


def test_the_array_shapes_must_match_the_frames():
    encoder = FrameTransformsEncoder(NAMES, WORLD_FRAME)
    with pytest.raises(ValueError):
        encoder.encode(np.zeros((2, 3)), np.zeros((2, 4)), 0)


def _rotations() -> np.ndarray:
    """Random rotations, near-identity ones (1e-7 rad) and near-half-turns about each axis."""
    from pydrake.common.eigen_geometry import AngleAxis
    from pydrake.math import RotationMatrix

    rng = np.random.default_rng(3)
    axes = list(rng.normal(size=(40, 3))) + [np.eye(3)[i] for i in range(3)] * 3
    angles = list(rng.uniform(-np.pi, np.pi, 40)) + [1e-7, np.pi - 1e-7, np.pi] * 3
    return np.array([RotationMatrix(AngleAxis(a, v / np.linalg.norm(v))).matrix()
                     for a, v in zip(angles, axes, strict=True)])


def _matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def test_quaternions_of_rotations_are_exact_to_rounding():
    from pact_drake.logs.mcap_system import quaternions_of

    R = _rotations()
    q = quaternions_of(R)
    assert np.all(q[:, 0] >= 0)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15, rtol=0)
    assert max(np.abs(_matrix(qi) - Ri).max() for qi, Ri in zip(q, R, strict=True)) < 1e-14


def test_the_diagonal_formula_fails_the_same_check():
    # Positive control: all four components from the diagonal (the formula /tf used before)
    # lose half the digits of a small component.
    R = _rotations()
    d0, d1, d2 = R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]
    q = np.column_stack([
        np.sqrt(np.maximum(0, 1 + d0 + d1 + d2)) / 2,
        np.copysign(np.sqrt(np.maximum(0, 1 + d0 - d1 - d2)) / 2, R[:, 2, 1] - R[:, 1, 2]),
        np.copysign(np.sqrt(np.maximum(0, 1 - d0 + d1 - d2)) / 2, R[:, 0, 2] - R[:, 2, 0]),
        np.copysign(np.sqrt(np.maximum(0, 1 - d0 - d1 + d2)) / 2, R[:, 1, 0] - R[:, 0, 1])])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    assert max(np.abs(_matrix(qi) - Ri).max() for qi, Ri in zip(q, R, strict=True)) > 1e-10
