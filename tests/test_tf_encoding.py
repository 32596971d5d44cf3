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
