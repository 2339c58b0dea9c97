"""Multi-body skeleton input in the Azure Kinect ROS driver's MarkerArray convention.

The driver publishes, per camera frame, one ``visualization_msgs/MarkerArray``
holding one SPHERE marker per tracked joint of every tracked body:
``marker.id = body_id * 100 + joint_index`` with the joint index in K4ABT order
(``ngc_ros.data.k4abt``), ``marker.pose.position`` = joint position in
metres, ``header`` = capture stamp and depth-camera frame.

Reading never repairs a body: one with a missing, duplicated or out-of-range
joint, or whose markers disagree on stamp or frame, is left out of the frames
and reported as a :class:`BodyIssue`, so the caller can count and log it.
Markers whose action is not ADD (e.g. a leading DELETEALL) carry no joint and
are skipped.
"""

from collections import defaultdict
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Pose, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from msg_adapters.skeleton import StampedJoints
from msg_adapters.stamps import (
    duration_from_seconds,
    header_fields,
    make_header,
    nanosec_is_valid,
)
from msg_adapters.xyz import as_xyz_array, points_from_xyz

MARKER_IDS_PER_BODY = 100
_INT32_MAX = 2**31 - 1

# Reasons a body is left out, as reported in BodyIssue.reason.
NEGATIVE_ID = 'negative_id'
JOINT_OUT_OF_RANGE = 'joint_out_of_range'
DUPLICATE_JOINTS = 'duplicate_joints'
MISSING_JOINTS = 'missing_joints'
MIXED_HEADERS = 'mixed_headers'
BODY_ISSUE_REASONS = (NEGATIVE_ID, JOINT_OUT_OF_RANGE, DUPLICATE_JOINTS, MISSING_JOINTS,
                      MIXED_HEADERS)


@dataclass(frozen=True)
class BodyIssue:
    """Why one body of a marker array was left out."""

    body_id: int
    reason: str  # one of BODY_ISSUE_REASONS
    joints: tuple[int, ...] = ()  # the joint indices concerned, if any

    def describe(self) -> str:
        """Return a one-line human-readable account, for log messages."""
        joints = f' (joints {list(self.joints)})' if self.joints else ''
        return f'body {self.body_id}: {self.reason.replace("_", " ")}{joints}'


@dataclass(frozen=True)
class BodyFrames:
    """The complete bodies of one marker array and the issues of the others."""

    bodies: dict[int, StampedJoints]
    issues: tuple[BodyIssue, ...]


def bodies_from_marker_array(msg: MarkerArray, joint_count: int) -> BodyFrames:
    """Return each complete body of a body-tracking array as (joint_count, 3) joints.

    ``joint_count`` is the tracker's skeleton size (the Azure Kinect driver's K4ABT
    skeleton: ``len(ngc_ros.data.k4abt.K4ABT_JOINT_NAMES)``, which the caller knows:
    this package imports nothing of ngc_ros).

    Raises ValueError unless 1 <= joint_count <= 100 (the id scheme's room).
    """
    if not 1 <= joint_count <= MARKER_IDS_PER_BODY:
        raise ValueError(f'joint_count must lie in [1, {MARKER_IDS_PER_BODY}], got {joint_count}')
    by_body: dict[int, list[Marker]] = defaultdict(list)
    issues: list[BodyIssue] = []
    for marker in msg.markers:
        if marker.action != Marker.ADD:
            continue
        if marker.id < 0:
            issues.append(BodyIssue(marker.id // MARKER_IDS_PER_BODY, NEGATIVE_ID))
        else:
            by_body[marker.id // MARKER_IDS_PER_BODY].append(marker)
    bodies = {}
    for body_id, markers in sorted(by_body.items()):
        body_issues = _body_issues(body_id, markers, joint_count)
        if body_issues:
            issues.extend(body_issues)
            continue
        joints = np.empty((joint_count, 3))
        for marker in markers:
            position = marker.pose.position
            joints[marker.id % MARKER_IDS_PER_BODY] = (position.x, position.y, position.z)
        header = markers[0].header
        bodies[body_id] = StampedJoints(joints, *header_fields(header),
                                        nanosec_is_valid(header.stamp.nanosec))
    return BodyFrames(bodies, tuple(issues))


def _body_issues(body_id: int, markers: list[Marker], joint_count: int) -> list[BodyIssue]:
    """Return what prevents ``markers`` from forming one complete skeleton."""
    indices = [m.id % MARKER_IDS_PER_BODY for m in markers]
    counts = np.bincount(indices, minlength=MARKER_IDS_PER_BODY)
    checks = [
        (JOINT_OUT_OF_RANGE, np.flatnonzero(counts[joint_count:]) + joint_count),
        (DUPLICATE_JOINTS, np.flatnonzero(counts[:joint_count] > 1)),
        (MISSING_JOINTS, np.flatnonzero(counts[:joint_count] == 0)),
    ]
    issues = [BodyIssue(body_id, reason, tuple(int(j) for j in joints))
              for reason, joints in checks if joints.size]
    if len({header_fields(m.header) for m in markers}) > 1:
        issues.append(BodyIssue(body_id, MIXED_HEADERS))
    return issues


def body_marker_array(bodies: Mapping[int, np.ndarray], stamp_ns: int, frame_id: str,
                      lifetime_s: float = 0.25, diameter_m: float = 0.05) -> MarkerArray:
    """Return the driver-convention marker array of ``{body_id: joints (N, 3)}``.

    This is what a body tracker would publish, e.g. for playback and tests.
    Raises ValueError for a negative body id, N > 100 (ids would collide) or
    ids beyond the int32 range.
    """
    markers = []
    for body_id, joints in bodies.items():
        xyz = as_xyz_array(joints, ('N',), f'joints of body {body_id}')
        first_id = body_id * MARKER_IDS_PER_BODY
        if body_id < 0 or len(xyz) > MARKER_IDS_PER_BODY or first_id + len(xyz) > _INT32_MAX:
            raise ValueError(f'body {body_id} with {len(xyz)} joints does not fit the '
                             f'id = body_id * {MARKER_IDS_PER_BODY} + joint scheme')
        markers.extend(
            Marker(header=make_header(stamp_ns, frame_id), id=first_id + joint,
                   type=Marker.SPHERE, action=Marker.ADD, pose=Pose(position=point),
                   scale=Vector3(x=diameter_m, y=diameter_m, z=diameter_m),
                   color=ColorRGBA(r=0.2, g=0.8, b=0.2, a=1.0),
                   lifetime=duration_from_seconds(lifetime_s))
            for joint, point in enumerate(points_from_xyz(xyz)))
    return MarkerArray(markers=markers)
