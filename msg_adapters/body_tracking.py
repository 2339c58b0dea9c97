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

A message is read only up to its first marker of a body beyond ``max_bodies``: the rest
of it is left unread and counted (``BodyFrames.markers_over_cap``), so that one huge
message (a thousand bodies, 25k markers) costs no more than ``max_bodies`` bodies' worth
of decoding. :func:`bodies_from_marker_array_cdr` reads the serialised bytes straight,
marker by marker, so the unread markers are never turned into message objects either.
"""

from collections import defaultdict
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from geometry_msgs.msg import Pose, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from msg_adapters.cdr import CdrReader
from msg_adapters.skeleton import StampedJoints
from msg_adapters.stamps import (
    NS_PER_S,
    duration_from_seconds,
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
    #: Markers left unread: those from the first marker of a body beyond ``max_bodies`` on.
    markers_over_cap: int = 0


class MarkerJoint(NamedTuple):
    """What the body-tracking reading takes from one marker."""

    marker_id: int
    action: int
    sec: int
    nanosec: int
    frame_id: str
    position: tuple[float, float, float]


def bodies_from_marker_array(msg: MarkerArray, joint_count: int,
                             max_bodies: int | None = None) -> BodyFrames:
    """Return each complete body of a body-tracking array as (joint_count, 3) joints.

    ``joint_count`` is the tracker's skeleton size (the Azure Kinect driver's K4ABT
    skeleton: ``len(ngc_ros.data.k4abt.K4ABT_JOINT_NAMES)``, which the caller knows:
    this package imports nothing of ngc_ros). ``max_bodies`` (None: no cap) cuts the
    message at its first marker of a body beyond that many (module docstring).

    Raises ValueError unless 1 <= joint_count <= 100 (the id scheme's room).
    """
    joints = (MarkerJoint(m.id, m.action, m.header.stamp.sec, m.header.stamp.nanosec,
                          m.header.frame_id, (m.pose.position.x, m.pose.position.y,
                                              m.pose.position.z)) for m in msg.markers)
    return _bodies(joints, len(msg.markers), joint_count, max_bodies)


def bodies_from_marker_array_cdr(data: bytes, joint_count: int,
                                 max_bodies: int | None = None) -> BodyFrames:
    """:func:`bodies_from_marker_array` of a serialised MarkerArray, without building it.

    Only the markers up to the cut are read. Raises ``msg_adapters.cdr.CdrFormatError``
    on bytes that are no MarkerArray, as far as they are read.
    """
    reader = CdrReader(data)
    count = reader.uint32()
    return _bodies(_marker_joints(reader, count), count, joint_count, max_bodies)


def _marker_joints(reader: CdrReader, count: int) -> Iterator[MarkerJoint]:
    """The ``count`` markers of a MarkerArray's sequence, each read only when asked for.

    Every field after the position is passed over in declaration order (Jazzy's
    visualization_msgs/Marker): orientation and scale, colour, lifetime, frame_locked,
    points, colors, texture_resource, texture (CompressedImage), uv_coordinates, text,
    mesh_resource, mesh_file, mesh_use_embedded_materials.
    """
    for _ in range(count):
        sec, nanosec = reader.time()
        frame_id = reader.string()
        reader.string()                      # ns
        marker_id = reader.int32()
        reader.int32()                       # type
        action = reader.int32()
        x, y, z = reader.float64s(3)
        reader.skip(7 * 8, 8)                # orientation xyzw, scale xyz
        reader.skip(4 * 4 + 2 * 4 + 1, 4)    # color rgba, lifetime, frame_locked
        reader.skip_sequence(3 * 8, 8)       # points
        reader.skip_sequence(4 * 4, 4)       # colors
        reader.string()                      # texture_resource
        reader.time()                        # texture.header
        reader.string()
        reader.string()                      # texture.format
        reader.skip_sequence(1, 1)           # texture.data
        reader.skip_sequence(2 * 4, 4)       # uv_coordinates
        reader.string()                      # text
        reader.string()                      # mesh_resource
        reader.string()                      # mesh_file.filename
        reader.skip_sequence(1, 1)           # mesh_file.data
        reader.skip(1, 1)                    # mesh_use_embedded_materials
        yield MarkerJoint(marker_id, action, sec, nanosec, frame_id,
                          (float(x), float(y), float(z)))


def _bodies(markers: Iterator[MarkerJoint], count: int, joint_count: int,
            max_bodies: int | None) -> BodyFrames:
    """The bodies of ``count`` markers, read up to the first of a body beyond the cap."""
    if not 1 <= joint_count <= MARKER_IDS_PER_BODY:
        raise ValueError(f'joint_count must lie in [1, {MARKER_IDS_PER_BODY}], got {joint_count}')
    by_body: dict[int, list[MarkerJoint]] = defaultdict(list)
    issues: list[BodyIssue] = []
    seen: set[int] = set()
    read = 0
    for marker in markers:
        if marker.action != Marker.ADD:
            read += 1
            continue
        body_id = marker.marker_id // MARKER_IDS_PER_BODY
        if body_id not in seen and max_bodies is not None and len(seen) >= max_bodies:
            break
        read += 1
        seen.add(body_id)
        if marker.marker_id < 0:
            issues.append(BodyIssue(body_id, NEGATIVE_ID))
        else:
            by_body[body_id].append(marker)
    bodies = {}
    for body_id, body_markers in sorted(by_body.items()):
        body_issues = _body_issues(body_id, body_markers, joint_count)
        if body_issues:
            issues.extend(body_issues)
            continue
        joints = np.empty((joint_count, 3))
        for marker in body_markers:
            joints[marker.marker_id % MARKER_IDS_PER_BODY] = marker.position
        first = body_markers[0]
        bodies[body_id] = StampedJoints(joints, first.sec * NS_PER_S + first.nanosec,
                                        first.frame_id, nanosec_is_valid(first.nanosec))
    return BodyFrames(bodies, tuple(issues), count - read)


def _body_issues(body_id: int, markers: list[MarkerJoint], joint_count: int
                 ) -> list[BodyIssue]:
    """Return what prevents ``markers`` from forming one complete skeleton."""
    indices = [m.marker_id % MARKER_IDS_PER_BODY for m in markers]
    counts = np.bincount(indices, minlength=MARKER_IDS_PER_BODY)
    checks = [
        (JOINT_OUT_OF_RANGE, np.flatnonzero(counts[joint_count:]) + joint_count),
        (DUPLICATE_JOINTS, np.flatnonzero(counts[:joint_count] > 1)),
        (MISSING_JOINTS, np.flatnonzero(counts[:joint_count] == 0)),
    ]
    issues = [BodyIssue(body_id, reason, tuple(int(j) for j in joints))
              for reason, joints in checks if joints.size]
    if len({(m.sec, m.nanosec, m.frame_id) for m in markers}) > 1:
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
