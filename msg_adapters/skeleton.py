"""geometry_msgs/PoseArray <-> one skeleton frame.

Topic contract: ``poses[i].position`` is joint *i* of the configured layout in
metres, ``header.stamp`` the capture time, ``header.frame_id`` the sensor frame.
Orientations carry no information and are written as identity.
:func:`joints_from_pose_array_cdr` reads the same fields straight from the
serialised bytes (offline replay reads thousands of frames from a bag).
"""

from typing import NamedTuple

import numpy as np
from geometry_msgs.msg import Pose, PoseArray

from msg_adapters.cdr import CdrReader
from msg_adapters.stamps import NS_PER_S, header_fields, make_header, nanosec_is_valid
from msg_adapters.xyz import as_xyz_array, points_from_xyz, xyz_from_points


class StampedJoints(NamedTuple):
    """One skeleton frame as the core consumes it."""

    joints: np.ndarray  # (N, 3) float64, metres
    stamp_ns: int
    frame_id: str
    #: False when the stamp's nanoseconds are out of range (>= 1e9): no valid time.
    stamp_valid: bool = True


def pose_array_from_joints(joints: np.ndarray, stamp_ns: int, frame_id: str) -> PoseArray:
    """Return the PoseArray of an (N, 3) joint array; ValueError on another shape."""
    xyz = as_xyz_array(joints, ('N',), 'joints')
    return PoseArray(
        header=make_header(stamp_ns, frame_id),
        poses=[Pose(position=point) for point in points_from_xyz(xyz)],
    )


def joints_from_pose_array(msg: PoseArray) -> StampedJoints:
    """Return the joints (N, 3), stamp and frame of a PoseArray (N may be 0)."""
    stamp_ns, frame_id = header_fields(msg.header)
    return StampedJoints(xyz_from_points(p.position for p in msg.poses), stamp_ns, frame_id,
                         nanosec_is_valid(msg.header.stamp.nanosec))


def joints_from_pose_array_cdr(data: bytes) -> StampedJoints:
    """:func:`joints_from_pose_array` of a serialised PoseArray, without building the message.

    Raises ``msg_adapters.cdr.CdrFormatError`` on bytes that are no PoseArray.
    """
    reader = CdrReader(data)
    sec, nanosec = reader.time()
    frame_id = reader.string()
    count = reader.uint32()
    poses = reader.float64s(7 * count).reshape(count, 7)  # position xyz, orientation xyzw
    return StampedJoints(np.ascontiguousarray(poses[:, :3]), sec * NS_PER_S + nanosec, frame_id,
                         nanosec_is_valid(nanosec))
