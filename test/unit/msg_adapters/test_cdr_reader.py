"""Reading PoseArrays from their CDR bytes gives what rclpy's deserialiser gives."""
import struct

import numpy as np
import pytest
from geometry_msgs.msg import Pose, PoseArray
from rclpy.serialization import deserialize_message, serialize_message

from msg_adapters.cdr import CdrFormatError
from msg_adapters.skeleton import (
    joints_from_pose_array,
    joints_from_pose_array_cdr,
    pose_array_from_joints,
)
from msg_adapters.stamps import make_header


@pytest.mark.parametrize('frame_id', ['', 'c', 'cam', 'depth_camera_link', 'kamera_ü'])
@pytest.mark.parametrize('joints', [0, 1, 25, 32])
def test_cdr_read_equals_the_message_read(frame_id, joints):
    rng = np.random.default_rng(joints)
    msg = pose_array_from_joints(rng.normal(size=(joints, 3)), 1_700_000_000_123_456_789,
                                 frame_id)
    for pose in msg.poses:  # orientations are skipped, whatever they hold
        pose.orientation.x, pose.orientation.w = 0.3, 0.9
    want = joints_from_pose_array(msg)
    got = joints_from_pose_array_cdr(serialize_message(msg))
    assert (got.stamp_ns, got.frame_id) == (want.stamp_ns, want.frame_id)
    assert got.joints.dtype == np.float64 and got.joints.shape == (joints, 3)
    np.testing.assert_array_equal(got.joints, want.joints)


def test_big_endian_cdr_with_known_values():
    # Header stamp (sec 7, nanosec 5), frame_id "ab" (length 3 with its NUL), one pose.
    body = struct.pack('>iI', 7, 5) + struct.pack('>I', 3) + b'ab\x00' + b'\x00'  # pad to 4
    body += struct.pack('>I', 1) + bytes(4)  # pose count, pad to 8
    body += struct.pack('>7d', 1.5, -2.0, 0.25, 0.0, 0.0, 0.0, 1.0)
    got = joints_from_pose_array_cdr(b'\x00\x00\x00\x00' + body)
    assert got.stamp_ns == 7_000_000_005 and got.frame_id == 'ab'
    assert got.joints.tolist() == [[1.5, -2.0, 0.25]]


@pytest.mark.parametrize('damage, match', [
    (lambda data: data[:-8], 'message ends'),
    (lambda data: b'\x00\x07' + data[2:], 'not a plain CDR'),
    (lambda data: data[:2], 'not a plain CDR'),
    (lambda data: data[:12] + b'\xff\xff\xff\x7f' + data[16:], 'message ends'),
])
def test_damaged_bytes_are_a_format_error(damage, match):
    msg = PoseArray(header=make_header(10, 'cam'), poses=[Pose() for _ in range(3)])
    with pytest.raises(CdrFormatError, match=match):
        joints_from_pose_array_cdr(damage(serialize_message(msg)))


def test_a_huge_pose_count_is_refused_without_allocating():
    msg = PoseArray(header=make_header(10, 'cam'), poses=[])
    data = serialize_message(msg)
    with pytest.raises(CdrFormatError, match='do not fit'):
        joints_from_pose_array_cdr(data[:-4] + struct.pack('<I', 2**31))


@pytest.mark.parametrize('frame_id_bytes', [
    b'ab\x00',          # plain
    b'\xffbc\x00',      # not UTF-8
    b'a\x00c\x00',      # an embedded NUL
    b'',                # a zero length
    b'abc',             # no terminating NUL
])
def test_strings_are_read_as_rclpy_reads_them(frame_id_bytes):
    body = struct.pack('<iI', 7, 5) + struct.pack('<I', len(frame_id_bytes)) + frame_id_bytes
    body += bytes(-len(body) % 4) + struct.pack('<I', 0)  # no poses
    data = b'\x00\x01\x00\x00' + body
    want = deserialize_message(data, PoseArray)
    got = joints_from_pose_array_cdr(data)
    assert got.frame_id == want.header.frame_id
    assert got.stamp_ns == 7_000_000_005 and got.joints.shape == (0, 3)
