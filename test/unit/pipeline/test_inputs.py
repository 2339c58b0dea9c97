"""Input messages decoded into (body id, Frame) pairs: from the object and from its bytes.

The node subscribes raw and decodes bytes, offline replay reads bag bytes; both must
give what decoding the message object gives.
"""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from msg_adapters.body_tracking import MISSING_JOINTS, body_marker_array
from msg_adapters.cdr import CdrFormatError
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.topics import MarkerArray, PoseArray
from ngc_ros.pipeline.inputs import input_decoder


def frames_of(decoded):
    return [(body, frame.stamp_ns, frame.frame_id, frame.joints.tolist())
            for body, frame in decoded.frames]


def test_a_pose_array_is_body_0_from_the_object_and_from_its_bytes():
    decoder = input_decoder('pose_array', 25, 16)
    joints = np.arange(75.0).reshape(25, 3) / 10
    msg = pose_array_from_joints(joints, 1_500_000_123, 'cam')
    decoded, from_bytes = decoder.decode(msg), decoder.decode_cdr(serialize_message(msg))
    assert decoder.msg_type is PoseArray
    assert frames_of(decoded) == frames_of(from_bytes) == [
        (0, 1_500_000_123, 'cam', joints.tolist())]
    assert decoded.issues == from_bytes.issues == () and decoded.markers_over_cap == 0


def test_body_markers_read_up_to_the_cap_and_report_what_they_left_out():
    decoder = input_decoder('body_markers', 25, 2)
    rng = np.random.default_rng(1)
    bodies = {0: rng.normal(size=(25, 3)), 3: rng.normal(size=(25, 3)),
              5: rng.normal(size=(25, 3))}
    msg = body_marker_array(bodies, 7, 'cam')
    decoded, from_bytes = decoder.decode(msg), decoder.decode_cdr(serialize_message(msg))
    assert decoder.msg_type is MarkerArray
    assert frames_of(decoded) == frames_of(from_bytes)
    assert [body for body, *_ in frames_of(decoded)] == [0, 3]       # body 5 beyond the cap
    np.testing.assert_allclose(decoded.frames[1][1].joints, bodies[3])
    assert decoded.markers_over_cap == from_bytes.markers_over_cap == 25


def test_an_incomplete_body_is_an_issue_not_a_frame():
    decoder = input_decoder('body_markers', 32, 16)
    msg = body_marker_array({1: np.zeros((32, 3)), 2: np.ones((31, 3))}, 7, 'cam')
    for decoded in (decoder.decode(msg), decoder.decode_cdr(serialize_message(msg))):
        assert [body for body, _ in decoded.frames] == [1]
        assert [(i.body_id, i.reason, i.joints) for i in decoded.issues] == [
            (2, MISSING_JOINTS, (31,))]


def test_bytes_that_are_no_message_and_an_unknown_type_are_refused():
    with pytest.raises(CdrFormatError, match='message ends at byte'):
        input_decoder('pose_array', 25, 16).decode_cdr(b'\x00\x01\x00\x00abc')
    with pytest.raises(ValueError, match='input_type must be one of'):
        input_decoder('kinect', 32, 16)
