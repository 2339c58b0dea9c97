"""Round trips of every msg_adapters converter through real messages and the wire.

Each adapter is checked array -> message -> serialize -> deserialize -> array,
plus the ValueError raised for each kind of malformed input. The adapters that
write CDR straight from numpy are checked byte for byte against the message
built from rclpy objects field by field and serialised with zeroed padding.
"""


import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Transform, Twist, Vector3
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import ColorRGBA, Float32MultiArray, MultiArrayDimension, String
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray, UVCoordinate

from msg_adapters import (
    action,
    body_tracking,
    bounds,
    diagnostics,
    markers,
    skeleton,
    stamps,
    trajectory,
)
from msg_adapters.cdr import CdrFormatError, CdrTemplate, CdrWriter
from msg_adapters.stamps import NS_PER_S
from ngc_ros.bags.message_types import serialize
from ngc_ros.data.k4abt import K4ABT_JOINT_NAMES

K4ABT = len(K4ABT_JOINT_NAMES)

STAMP_NS = 1_700_000_123_456_789_012 // 1000  # an ordinary wall-clock stamp in 2023
FRAME = 'depth_camera_link'


def through_wire(msg):
    """Return ``msg`` after CDR serialisation and deserialisation, as DDS delivers it."""
    return deserialize_message(serialize_message(msg), type(msg))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(7)


class TestStamps:
    @pytest.mark.parametrize('stamp_ns', [0, 1, NS_PER_S - 1, NS_PER_S, STAMP_NS,
                                          (2**31 - 1) * NS_PER_S + NS_PER_S - 1])
    def test_time_round_trip(self, stamp_ns):
        msg = through_wire(stamps.stamp_from_ns(stamp_ns))
        assert 0 <= msg.nanosec < NS_PER_S
        assert stamps.ns_from_stamp(msg) == stamp_ns

    def test_time_fields(self):
        assert stamps.stamp_from_ns(3 * NS_PER_S + 25) == Time(sec=3, nanosec=25)

    @pytest.mark.parametrize('stamp_ns', [-1, 2**31 * NS_PER_S])
    def test_unrepresentable_time_raises(self, stamp_ns):
        with pytest.raises(ValueError, match='stamp'):
            stamps.stamp_from_ns(stamp_ns)

    @pytest.mark.parametrize(('seconds', 'sec', 'nanosec'), [
        (0.0, 0, 0), (0.04, 0, 40_000_000), (1.5, 1, 500_000_000), (-0.25, -1, 750_000_000)])
    def test_duration_round_trip(self, seconds, sec, nanosec):
        msg = through_wire(stamps.duration_from_seconds(seconds))
        assert (msg.sec, msg.nanosec) == (sec, nanosec)
        assert stamps.seconds_from_duration(msg) == pytest.approx(seconds, abs=1e-9)

    def test_unrepresentable_duration_raises(self):
        with pytest.raises(ValueError, match='duration'):
            stamps.duration_from_seconds(2.0**31)

    def test_clock_round_trip(self):
        msg = through_wire(stamps.clock_from_ns(STAMP_NS))
        assert stamps.ns_from_clock(msg) == STAMP_NS

    def test_header_round_trip(self):
        msg = through_wire(stamps.make_header(STAMP_NS, FRAME))
        assert stamps.header_fields(msg) == (STAMP_NS, FRAME)


class TestSkeleton:
    def test_pose_array_round_trip(self, rng):
        joints = rng.normal(size=(25, 3))
        msg = through_wire(skeleton.pose_array_from_joints(joints, STAMP_NS, FRAME))
        assert [(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
                for p in msg.poses] == [(0.0, 0.0, 0.0, 1.0)] * 25
        back = skeleton.joints_from_pose_array(msg)
        assert back.joints.dtype == np.float64
        np.testing.assert_array_equal(back.joints, joints)
        assert (back.stamp_ns, back.frame_id) == (STAMP_NS, FRAME)

    def test_empty_pose_array_reads_as_no_joints(self):
        msg = through_wire(skeleton.pose_array_from_joints(np.empty((0, 3)), STAMP_NS, FRAME))
        assert skeleton.joints_from_pose_array(msg).joints.shape == (0, 3)

    @pytest.mark.parametrize('shape', [(25, 2), (25,), (2, 25, 3)])
    def test_wrong_shape_raises(self, shape):
        with pytest.raises(ValueError, match=r'joints must have shape \(N, 3\)'):
            skeleton.pose_array_from_joints(np.zeros(shape), STAMP_NS, FRAME)

    def test_non_numeric_raises(self):
        with pytest.raises(ValueError, match='numeric'):
            skeleton.pose_array_from_joints([['a', 'b', 'c']], STAMP_NS, FRAME)


@pytest.fixture(params=['message', 'cdr'])
def read(request):
    """Reads a trajectory message as the deserialised object or straight from its bytes."""
    if request.param == 'message':
        return trajectory.motion_from_trajectory
    return lambda msg: trajectory.motion_from_trajectory_cdr(serialize_message(msg))


class TestTrajectory:
    NAMES = tuple(f'joint_{i}' for i in range(25))

    def make(self, future, dt_s=0.04, names=NAMES):
        return trajectory.trajectory_from_motion(future, STAMP_NS, FRAME, names, dt_s)

    def test_round_trip(self, read, rng):
        future = rng.normal(size=(10, 25, 3))
        msg = through_wire(self.make(future))
        assert [(p.time_from_start.sec, p.time_from_start.nanosec) for p in msg.points] == [
            (0, 40_000_000 * (k + 1)) for k in range(10)]
        assert all(t.rotation.w == 1.0 and t.rotation.x == 0.0
                   for p in msg.points for t in p.transforms)
        assert all(len(p.velocities) == 0 and len(p.accelerations) == 0 for p in msg.points)
        back = read(msg)
        np.testing.assert_array_equal(back.future, future)
        assert (back.stamp_ns, back.frame_id, back.joint_names) == (STAMP_NS, FRAME, self.NAMES)
        assert back.dt_s == pytest.approx(0.04, abs=1e-12)

    def test_non_decimal_period_round_trip(self, read, rng):
        msg = through_wire(self.make(rng.normal(size=(25, 25, 3)), dt_s=1 / 30))
        assert read(msg).dt_s == pytest.approx(1 / 30, abs=1e-10)

    def test_names_count_mismatch_raises(self, rng):
        with pytest.raises(ValueError, match='24 joint names given for 25 joints'):
            self.make(rng.normal(size=(10, 25, 3)), names=self.NAMES[:-1])

    @pytest.mark.parametrize('shape', [(25, 3), (10, 25, 2), (0, 25, 3)])
    def test_wrong_shape_raises(self, shape):
        with pytest.raises(ValueError, match='future must'):
            self.make(np.zeros(shape))

    @pytest.mark.parametrize('dt_s', [0.0, -0.04, float('nan'), float('inf')])
    def test_bad_period_raises(self, dt_s, rng):
        with pytest.raises(ValueError, match='dt_s'):
            self.make(rng.normal(size=(10, 25, 3)), dt_s=dt_s)

    def test_reading_no_points_raises(self, read, rng):
        msg = self.make(rng.normal(size=(2, 25, 3)))
        msg.points = []
        with pytest.raises(ValueError, match='no points'):
            read(msg)

    def test_reading_short_point_raises(self, read, rng):
        msg = self.make(rng.normal(size=(3, 25, 3)))
        msg.points[1].transforms = msg.points[1].transforms[:-1]
        with pytest.raises(ValueError, match='point 1 has 24 transforms for 25 joint names'):
            read(msg)

    def test_reading_uneven_times_raises(self, read, rng):
        msg = self.make(rng.normal(size=(3, 25, 3)))
        msg.points[0].time_from_start = stamps.duration_from_seconds(0.05)
        with pytest.raises(ValueError, match=r'not \(k\+1\)\*dt'):
            read(msg)

    def test_transform_default_is_identity(self):
        rotation = Transform().rotation
        assert (rotation.x, rotation.y, rotation.z, rotation.w) == (0.0, 0.0, 0.0, 1.0)

    # Frame ids of every length modulo 8 move the float64 fields across alignment cases.
    @pytest.mark.parametrize('frame_id', ['', 'w', 'world', FRAME, 'camera_l', 'abcdefghi'])
    @pytest.mark.parametrize(('horizon', 'joints', 'dt_s'), [(10, 25, 0.04), (1, 1, 1 / 30),
                                                               (3, 2, 0.5)])
    def test_wire_form_is_the_message_built_field_by_field(self, rng, frame_id, horizon,
                                                           joints, dt_s):
        future = rng.normal(size=(horizon, joints, 3))
        names = [f'j{i}' * (i % 3 + 1) for i in range(joints)]
        expected = trajectory_built_by_rclpy(future, STAMP_NS, frame_id, names, dt_s)
        data = trajectory.trajectory_cdr(future, STAMP_NS, frame_id, names, dt_s)
        assert data == serialize(expected)
        assert deserialize_message(data, MultiDOFJointTrajectory) == through_wire(expected)


class TestAction:
    def test_label_round_trip(self):
        msg = through_wire(action.label_message('walking'))
        assert action.label_from_message(msg) == 'walking'

    def test_scores_round_trip(self):
        scores = np.array([0.1, 0.7, 0.2])
        msg = through_wire(action.scores_message(scores))
        (dim,) = msg.layout.dim
        assert (dim.label, dim.size, dim.stride, msg.layout.data_offset) == ('class', 3, 3, 0)
        back = action.scores_from_message(msg)
        assert back.dtype == np.float32
        np.testing.assert_array_equal(back, scores.astype(np.float32))

    @pytest.mark.parametrize('scores', [np.zeros((2, 3)), np.zeros(0), np.array(['a', 'b'])])
    def test_bad_scores_raise(self, scores):
        with pytest.raises(ValueError, match='non-empty 1-D numeric'):
            action.scores_message(scores)

    @pytest.mark.parametrize('dims', [
        [('label', 3, 3)], [('class', 2, 2)], [('class', 3, 3), ('class', 1, 1)], []])
    def test_reading_other_layout_raises(self, dims):
        msg = Float32MultiArray(data=[0.1, 0.7, 0.2])
        msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride)
                          for label, size, stride in dims]
        with pytest.raises(ValueError, match='scores layout'):
            action.scores_from_message(msg)


class TestBounds:
    def test_round_trip_pairs_with_the_trajectory_stamp(self, rng):
        radii = rng.uniform(0.0, 0.5, size=(4, 5))
        msg = deserialize_message(bounds.bounds_cdr(radii, STAMP_NS), Float32MultiArray)
        assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [
            ('horizon', 4, 20), ('joint', 5, 5), (f'stamp_ns={STAMP_NS}', 1, 1)]
        assert msg.layout.data_offset == 0
        read = bounds.bounds_from_message(msg)
        assert read.stamp_ns == STAMP_NS
        np.testing.assert_array_equal(read.radii, radii.astype(np.float32))
        # row-major: data[k * N + j] is step k, joint j
        assert msg.data[2 * 5 + 3] == np.float32(radii[2, 3])

    @pytest.mark.parametrize('radii', [np.zeros((0, 5)), np.zeros(5), np.full((2, 3), -0.1),
                                       np.full((2, 3), np.nan)])
    def test_bad_radii_raise(self, radii):
        with pytest.raises(ValueError, match='radii'):
            bounds.bounds_cdr(radii, STAMP_NS)

    @pytest.mark.parametrize('dims', [
        [('horizon', 2, 6), ('joint', 3, 3)],
        [('horizon', 2, 6), ('joint', 3, 3), ('stamp', 1, 1)],
        [('horizon', 2, 6), ('joint', 3, 3), ('stamp_ns=12x', 1, 1)],
        [('joint', 2, 6), ('horizon', 3, 3), ('stamp_ns=12', 1, 1)],
        [('horizon', 2, 5), ('joint', 3, 3), ('stamp_ns=12', 1, 1)]])
    def test_reading_other_layout_raises(self, dims):
        msg = deserialize_message(bounds.bounds_cdr(np.ones((2, 3)), 12), Float32MultiArray)
        msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=stride)
                          for label, size, stride in dims]
        with pytest.raises(ValueError, match='bounds layout'):
            bounds.bounds_from_message(msg)


class TestSkeletonMarkers:
    EDGES = [(1, 0), (2, 1), (3, 1), (4, 3)]

    def test_bound_spheres_sit_on_the_farthest_step(self, rng):
        future, radii = rng.normal(size=(4, 5, 3)), rng.uniform(0.01, 0.3, size=(4, 5))
        msg = through_wire(markers.skeleton_markers(future, None, self.EDGES, STAMP_NS, FRAME,
                                                    body_id=2, bounds=radii))
        spheres = [m for m in msg.markers if m.ns == 'ngc/body_2/bounds']
        assert [m.id for m in spheres] == list(range(5))
        for joint, sphere in enumerate(spheres):
            assert (sphere.type, sphere.action) == (Marker.SPHERE, Marker.ADD)
            position = sphere.pose.position
            np.testing.assert_array_equal([position.x, position.y, position.z],
                                          future[-1, joint])
            assert sphere.scale.x == sphere.scale.y == sphere.scale.z == 2 * radii[-1, joint]
            assert 0 < sphere.color.a < 1
        hidden = markers.SkeletonMarkerStyle(bounds=False)
        plain = markers.skeleton_markers(future, None, self.EDGES, STAMP_NS, FRAME, 2, hidden,
                                         radii)
        assert len(plain.markers) == len(msg.markers) - 5
        with pytest.raises(ValueError, match='bounds have shape'):
            markers.skeleton_markers(future, None, self.EDGES, STAMP_NS, FRAME, 2,
                                     bounds=radii[:, :4])

    def test_round_trip(self, rng):
        future, observed = rng.normal(size=(4, 5, 3)), rng.normal(size=(5, 3))
        style = markers.SkeletonMarkerStyle(lifetime_s=0.3, line_width_m=0.01)
        msg = through_wire(markers.skeleton_markers(
            future, observed, self.EDGES, STAMP_NS, FRAME, body_id=7, style=style))
        clear, now, *steps = msg.markers
        assert clear.action == Marker.DELETEALL and 'body_7' in clear.ns
        assert [m.id for m in steps] == [0, 1, 2, 3]
        for marker, joints in [(now, observed), *zip(steps, future, strict=True)]:
            assert 'body_7' in marker.ns
            assert (marker.type, marker.action) == (Marker.LINE_LIST, Marker.ADD)
            assert stamps.header_fields(marker.header) == (STAMP_NS, FRAME)
            assert stamps.seconds_from_duration(marker.lifetime) == pytest.approx(0.3)
            assert marker.scale.x == pytest.approx(0.01)
            np.testing.assert_array_equal(bone_ends(marker), [
                end for child, parent in self.EDGES for end in (joints[child], joints[parent])])
        assert now.ns != steps[0].ns
        assert (now.color.r, now.color.g, now.color.b) != (
            steps[0].color.r, steps[0].color.g, steps[0].color.b)
        alphas = [m.color.a for m in steps]
        assert alphas == sorted(alphas, reverse=True) and alphas[0] > alphas[-1]

    def test_without_observed(self, rng):
        msg = markers.skeleton_markers(rng.normal(size=(3, 5, 3)), None, self.EDGES,
                                       STAMP_NS, FRAME, body_id=0)
        assert [m.action for m in msg.markers] == [Marker.DELETEALL] + [Marker.ADD] * 3
        assert all(m.ns.endswith('/predicted') for m in msg.markers[1:])

    @pytest.mark.parametrize(('edges', 'match'), [
        ([(5, 0)], r'\[0, 5\)'), ([(-1, 0)], r'\[0, 5\)'), ([(1, 0, 2)], 'pairs')])
    def test_bad_edges_raise(self, edges, match, rng):
        with pytest.raises(ValueError, match=match):
            markers.skeleton_markers(rng.normal(size=(3, 5, 3)), None, edges,
                                     STAMP_NS, FRAME, body_id=0)

    def test_observed_joint_count_mismatch_raises(self, rng):
        with pytest.raises(ValueError, match='observed has 4 joints, future 5'):
            markers.skeleton_markers(rng.normal(size=(3, 5, 3)), rng.normal(size=(4, 3)),
                                     self.EDGES, STAMP_NS, FRAME, body_id=0)

    @pytest.mark.parametrize('frame_id', ['', 'w', 'world', FRAME, 'abcdefghi'])
    @pytest.mark.parametrize('body_id', [0, 7, 12])
    @pytest.mark.parametrize('with_observed', [True, False])
    @pytest.mark.parametrize('edges', [EDGES, []])
    @pytest.mark.parametrize('with_bounds', [True, False])
    def test_wire_form_is_the_message_built_field_by_field(self, rng, frame_id, body_id,
                                                           with_observed, edges, with_bounds):
        future, observed = rng.normal(size=(4, 5, 3)), rng.normal(size=(5, 3))
        radii = rng.uniform(0.0, 0.2, size=(4, 5)) if with_bounds else None
        style = markers.SkeletonMarkerStyle(lifetime_s=0.3, line_width_m=0.01)
        expected = reference_markers(future, observed if with_observed else None, edges,
                                     frame_id, f'ngc/body_{body_id}', style, radii)
        data = markers.skeleton_markers_cdr(future, observed if with_observed else None, edges,
                                            STAMP_NS, frame_id, body_id, style, radii)
        assert data == serialize(expected)
        assert deserialize_message(data, MarkerArray) == through_wire(expected)


def reference_markers(future, observed, edges, frame_id, body_ns, style,
                      radii=None) -> MarkerArray:
    """The marker array of the module docstring, built from rclpy objects field by field."""
    bones = [joint for edge in edges for joint in edge]

    def line_list(namespace, marker_id, joints, rgb, alpha):
        marker = Marker(header=stamps.make_header(STAMP_NS, frame_id), ns=namespace,
                        id=marker_id, type=Marker.LINE_LIST, action=Marker.ADD,
                        points=[Point(x=x, y=y, z=z) for x, y, z in joints[bones].tolist()],
                        color=ColorRGBA(r=rgb[0], g=rgb[1], b=rgb[2], a=float(alpha)),
                        lifetime=stamps.duration_from_seconds(style.lifetime_s))
        marker.scale.x = style.line_width_m
        return marker

    result = [Marker(header=stamps.make_header(STAMP_NS, frame_id), ns=body_ns,
                     action=Marker.DELETEALL)]
    if observed is not None:
        result.append(line_list(f'{body_ns}/observed', 0, observed, style.observed_rgb,
                                style.nearest_alpha))
    alphas = np.linspace(style.nearest_alpha, style.farthest_alpha, len(future))
    result.extend(line_list(f'{body_ns}/predicted', k, step, style.predicted_rgb, alpha)
                  for k, (step, alpha) in enumerate(zip(future, alphas, strict=True)))
    for joint, (centre, radius) in enumerate(zip(future[-1], [] if radii is None else radii[-1],
                                                 strict=False)):
        sphere = Marker(header=stamps.make_header(STAMP_NS, frame_id), ns=f'{body_ns}/bounds',
                        id=joint, type=Marker.SPHERE, action=Marker.ADD,
                        color=ColorRGBA(r=style.bounds_rgba[0], g=style.bounds_rgba[1],
                                        b=style.bounds_rgba[2], a=style.bounds_rgba[3]),
                        lifetime=stamps.duration_from_seconds(style.lifetime_s))
        sphere.pose.position = Point(x=centre[0], y=centre[1], z=centre[2])
        sphere.scale = Vector3(x=2 * radius, y=2 * radius, z=2 * radius)
        result.append(sphere)
    return MarkerArray(markers=result)


def test_cdr_padding_is_zero():
    """A float64 after a 5-byte string waits for its 8-byte boundary on zero bytes."""
    writer = CdrWriter()
    writer.string('abcd')  # 4-byte length + 5 bytes: offset 9
    writer.float64s(np.array([1.5]))
    data = writer.data()
    assert data[:4] == b'\x00\x01\x00\x00' and len(data) == 4 + 16 + 8
    assert data[4 + 9:4 + 16] == bytes(7)
    assert np.frombuffer(data[-8:], '<f8')[0] == 1.5


def bone_ends(marker: Marker) -> np.ndarray:
    """Return the (2E, 3) line-list points of a marker."""
    return np.array([(p.x, p.y, p.z) for p in marker.points])


def read_both(msg: MarkerArray, max_bodies: int | None = None) -> body_tracking.BodyFrames:
    """The bodies of ``msg`` as read from the message object after a trip through the
    wire, checked equal to what reading its serialised bytes straight gives."""
    data = serialize_message(msg)
    result = body_tracking.bodies_from_marker_array(deserialize_message(data, MarkerArray),
                                                    K4ABT, max_bodies)
    raw = body_tracking.bodies_from_marker_array_cdr(data, K4ABT, max_bodies)
    assert (raw.issues, raw.markers_over_cap) == (result.issues, result.markers_over_cap)
    assert sorted(raw.bodies) == sorted(result.bodies)
    for body_id, frame in result.bodies.items():
        np.testing.assert_array_equal(raw.bodies[body_id].joints, frame.joints)
        assert raw.bodies[body_id][1:] == frame[1:]
    return result


class TestBodyTracking:
    @pytest.fixture
    def bodies(self, rng):
        return {0: rng.normal(size=(32, 3)), 3: rng.normal(size=(32, 3))}

    def marker_array(self, bodies) -> MarkerArray:
        return body_tracking.body_marker_array(bodies, STAMP_NS, FRAME)

    def test_round_trip(self, bodies):
        msg = through_wire(self.marker_array(bodies))
        assert sorted(m.id for m in msg.markers) == [*range(32), *range(300, 332)]
        result = body_tracking.bodies_from_marker_array(msg, K4ABT)
        assert result.issues == ()
        assert sorted(result.bodies) == [0, 3]
        for body_id, joints in bodies.items():
            frame = result.bodies[body_id]
            np.testing.assert_array_equal(frame.joints, joints)
            assert (frame.stamp_ns, frame.frame_id) == (STAMP_NS, FRAME)

    def test_control_markers_are_skipped(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers.insert(0, Marker(action=Marker.DELETEALL))
        result = read_both(msg)
        assert sorted(result.bodies) == [0, 3] and result.issues == ()

    def test_missing_joint_is_reported(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers = [m for m in msg.markers if m.id != 305]
        result = read_both(msg)
        assert sorted(result.bodies) == [0]
        assert result.issues == (body_tracking.BodyIssue(3, body_tracking.MISSING_JOINTS, (5,)),)
        assert result.issues[0].describe() == 'body 3: missing joints (joints [5])'

    def test_duplicate_joint_is_reported(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers.append(msg.markers[7])
        result = read_both(msg)
        assert sorted(result.bodies) == [3]
        assert result.issues == (
            body_tracking.BodyIssue(0, body_tracking.DUPLICATE_JOINTS, (7,)),)

    def test_joint_out_of_range_is_reported(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers.append(Marker(header=msg.markers[0].header, id=340, action=Marker.ADD))
        result = read_both(msg)
        assert sorted(result.bodies) == [0]
        assert result.issues == (
            body_tracking.BodyIssue(3, body_tracking.JOINT_OUT_OF_RANGE, (40,)),)

    def test_mixed_headers_are_reported(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers[3].header.stamp = stamps.stamp_from_ns(STAMP_NS + 1)
        result = read_both(msg)
        assert sorted(result.bodies) == [3]
        assert result.issues == (body_tracking.BodyIssue(0, body_tracking.MIXED_HEADERS),)

    def test_negative_id_is_reported(self, bodies):
        msg = self.marker_array(bodies)
        msg.markers.append(Marker(header=msg.markers[0].header, id=-5, action=Marker.ADD))
        result = read_both(msg)
        assert sorted(result.bodies) == [0, 3]
        assert [issue.reason for issue in result.issues] == [body_tracking.NEGATIVE_ID]

    @pytest.mark.parametrize(('bodies', 'match'), [
        ({-1: np.zeros((32, 3))}, 'does not fit'), ({0: np.zeros((101, 3))}, 'does not fit'),
        ({0: np.zeros((32, 2))}, r'joints of body 0 must have shape \(N, 3\)')])
    def test_writing_unrepresentable_bodies_raises(self, bodies, match):
        with pytest.raises(ValueError, match=match):
            self.marker_array(bodies)

    def test_every_marker_field_is_passed_over_in_the_bytes(self, bodies):
        """Markers carrying every optional field (points, colours, a texture, a mesh,
        text) are read from their bytes as from the message."""
        msg = self.marker_array(bodies)
        for marker in msg.markers[::5]:
            marker.ns, marker.text, marker.mesh_resource = 'body', 'hello', 'package://m.dae'
            marker.points = [Point(x=1.0, y=2.0, z=3.0)] * 3
            marker.colors = [ColorRGBA(r=0.5)] * 2
            marker.texture_resource = 'embedded://t'
            marker.texture.format, marker.texture.data = 'png', [1, 2, 3, 4, 5]
            marker.uv_coordinates = [UVCoordinate(u=0.1, v=0.2)] * 3
            marker.mesh_file.filename, marker.mesh_file.data = 'm.stl', [7] * 9
        result = read_both(msg)
        assert sorted(result.bodies) == [0, 3] and result.issues == ()

    def test_a_message_is_read_up_to_its_cap_of_bodies(self, rng):
        """Bodies beyond the cap are left unread and counted (their markers), before
        decoding: the bytes after the cut are never looked at."""
        bodies = {body: rng.normal(size=(32, 3)) for body in range(20)}
        msg = self.marker_array(bodies)
        msg.markers.insert(0, Marker(action=Marker.DELETEALL))
        result = read_both(msg, max_bodies=16)
        assert sorted(result.bodies) == list(range(16))
        assert result.markers_over_cap == 4 * 32
        assert read_both(msg).markers_over_cap == 0
        data = serialize_message(msg)
        # (the first marker of body 16 is read to find the cut; nothing after it)
        cut = len(serialize_message(MarkerArray(markers=msg.markers[:1 + 16 * 32 + 1])))
        garbage = data[:cut] + b'\xff' * (len(data) - cut)
        raw = body_tracking.bodies_from_marker_array_cdr(garbage, K4ABT, 16)
        assert sorted(raw.bodies) == list(range(16)) and raw.markers_over_cap == 4 * 32

    def test_bytes_that_are_no_marker_array_raise(self, bodies):
        data = serialize_message(self.marker_array(bodies))
        with pytest.raises(CdrFormatError):
            body_tracking.bodies_from_marker_array_cdr(data[:len(data) // 2], K4ABT)

    @pytest.mark.parametrize('joint_count', [0, 101])
    def test_reading_bad_joint_count_raises(self, joint_count):
        with pytest.raises(ValueError, match='joint_count'):
            body_tracking.bodies_from_marker_array(MarkerArray(), joint_count)

    def test_k4abt_joint_names(self):
        assert len(set(K4ABT_JOINT_NAMES)) == len(K4ABT_JOINT_NAMES) == 32
        assert K4ABT_JOINT_NAMES[:4] == ('PELVIS', 'SPINE_NAVEL', 'SPINE_CHEST', 'NECK')
        assert K4ABT_JOINT_NAMES.index('HEAD') == 26
        assert K4ABT_JOINT_NAMES[-1] == 'EAR_RIGHT'


class TestDiagnostics:
    def test_status_round_trip(self):
        values = {'input_rate_hz': 29.97, 'rejected_gap': 3, 'mode': 'timer'}
        msg = through_wire(diagnostics.diagnostic_status(
            'ngc_ros: predictor', 'body_0', diagnostics.WARN, 'buffer filling', values))
        assert msg.level == DiagnosticStatus.WARN
        fields = diagnostics.status_fields(msg)
        assert fields == diagnostics.StatusFields(
            'ngc_ros: predictor', 'body_0', diagnostics.WARN, 'buffer filling',
            {'input_rate_hz': '29.97', 'rejected_gap': '3', 'mode': 'timer'})
        assert float(fields.values['input_rate_hz']) == 29.97

    def test_array_round_trip(self):
        statuses = [diagnostics.diagnostic_status(f's{i}', '', diagnostics.OK, 'ok', {'i': i})
                    for i in range(2)]
        stamp_ns, fields = diagnostics.array_statuses(
            through_wire(diagnostics.diagnostic_array(statuses, STAMP_NS)))
        assert stamp_ns == STAMP_NS
        assert [(f.name, f.values) for f in fields] == [('s0', {'i': '0'}), ('s1', {'i': '1'})]

    @pytest.mark.parametrize('level', [-1, 4, 1.0])
    def test_bad_level_raises(self, level):
        with pytest.raises(ValueError, match='diagnostic level'):
            diagnostics.diagnostic_status('n', '', level, '', {})

    def test_reading_repeated_key_raises(self):
        msg = DiagnosticStatus(name='n', values=[KeyValue(key='k', value='1')] * 2)
        with pytest.raises(ValueError, match=r"repeats keys \['k'\]"):
            diagnostics.status_fields(msg)




def test_trajectory_bytes_with_velocities_and_damage():
    """The raw reader skips what the contract leaves out and refuses cut bytes."""
    msg = trajectory.trajectory_from_motion(np.ones((2, 3, 3)), STAMP_NS, FRAME, 'abc', 0.1)
    msg.points[0].velocities = [Twist(), Twist()]
    msg.points[1].accelerations = [Twist()]
    data = serialize_message(msg)
    back = trajectory.motion_from_trajectory_cdr(data)
    np.testing.assert_array_equal(back.future, np.ones((2, 3, 3)))
    assert back.joint_names == ('a', 'b', 'c') and back.dt_s == pytest.approx(0.1)
    with pytest.raises(CdrFormatError):
        trajectory.motion_from_trajectory_cdr(data[:-3])


@pytest.mark.parametrize('nanosec,valid', [(999_999_999, True), (NS_PER_S, False),
                                           (4_000_000_000, False)])
def test_a_stamp_with_nanoseconds_past_a_second_is_marked_invalid(nanosec, valid):
    msg = skeleton.pose_array_from_joints(np.ones((3, 3)), NS_PER_S, 'cam')
    msg.header.stamp = Time(sec=2**31 - 1, nanosec=nanosec)
    read = skeleton.joints_from_pose_array(msg)
    assert read.stamp_valid is valid
    from_cdr = skeleton.joints_from_pose_array_cdr(serialize_message(msg))
    assert (from_cdr.stamp_ns, from_cdr.stamp_valid) == (read.stamp_ns, valid)
    markers_msg = body_tracking.body_marker_array({0: np.ones((3, 3))}, NS_PER_S, 'cam')
    for marker in markers_msg.markers:
        marker.header.stamp = Time(sec=5, nanosec=nanosec)
    assert body_tracking.bodies_from_marker_array(markers_msg, 3).bodies[0].stamp_valid is valid


# The output encoders that fill cached CDR templates (`trajectory_cdr`,
# `skeleton_markers_cdr`: one template per frame id, names, sizes and style; only the
# stamp and the coordinates are written per call) and write the small messages straight
# from the values (`label_cdr`, `scores_cdr`) give rclpy's own bytes message after
# message: over runs of calls that reuse a template with other stamps and values (NaN,
# infinities, -0.0, subnormals), other frame ids (long ones too) and empty bone lists,
# so that a value left over from an earlier call would show.

LONG_FRAME = 'sensor/' + 'k' * 301
FRAMES = ['', 'w', 'camera_l', LONG_FRAME]
STAMPS_NS = [1, 1_700_000_000_123_456_789, stamps.MAX_STAMP_NS - 10**9]
ODD_VALUES = np.array([np.nan, np.inf, -np.inf, -0.0, 1e-310, 1e300])


def values(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """Normal coordinates with NaN, infinities, -0.0 and subnormals strewn in."""
    out = rng.normal(size=shape)
    flat = out.reshape(-1)
    flat[rng.choice(flat.size, size=min(flat.size, len(ODD_VALUES)), replace=False)] = \
        ODD_VALUES[:min(flat.size, len(ODD_VALUES))]
    return out


def trajectory_built_by_rclpy(future, stamp_ns, frame_id, names, dt_s):
    """The trajectory of the topic contract as rclpy objects, field by field."""
    return MultiDOFJointTrajectory(
        header=stamps.make_header(stamp_ns, frame_id), joint_names=names, points=[
            MultiDOFJointTrajectoryPoint(
                transforms=[Transform(translation=Vector3(x=x, y=y, z=z)) for x, y, z in step],
                time_from_start=stamps.duration_from_seconds((k + 1) * dt_s))
            for k, step in enumerate(future.tolist())])


def test_trajectories_reusing_a_template_are_rclpys():
    rng = np.random.default_rng(3)
    names = [f'joint_{i}' * (i % 4 + 1) for i in range(25)]
    for call in range(12):
        frame_id, stamp_ns = FRAMES[call % len(FRAMES)], STAMPS_NS[call % len(STAMPS_NS)]
        future = values(rng, (10, 25, 3))
        data = trajectory.trajectory_cdr(future, stamp_ns, frame_id, names, 0.04)
        expected = trajectory_built_by_rclpy(future, stamp_ns, frame_id, names, 0.04)
        assert data == serialize(expected)
        assert len(data) == len(serialize_message(expected))
        back = deserialize_message(data, MultiDOFJointTrajectory)
        assert (back.header.stamp, back.header.frame_id) == (expected.header.stamp, frame_id)
        read = trajectory.motion_from_trajectory_cdr(data)
        np.testing.assert_array_equal(read.future, future)  # NaN where NaN, -0.0 kept
        assert np.signbit(read.future).tolist() == np.signbit(future).tolist()


def test_markers_reusing_a_template_are_rclpys():
    rng = np.random.default_rng(4)
    style = markers.SkeletonMarkerStyle(lifetime_s=0.3)
    for call in range(12):
        frame_id, stamp_ns = FRAMES[call % len(FRAMES)], STAMPS_NS[call % len(STAMPS_NS)]
        edges = [] if call % 5 == 4 else [(1, 0), (2, 1), (3, 1), (4, 3)]
        observed = None if call % 3 == 2 else values(rng, (5, 3))
        future = values(rng, (4, 5, 3))
        data = markers.skeleton_markers_cdr(future, observed, edges, stamp_ns, frame_id,
                                            call % 2 * 9, style)
        expected = reference_markers(future, observed, edges, frame_id,
                                     f'ngc/body_{call % 2 * 9}', style)
        for marker in expected.markers:
            marker.header.stamp = stamps.stamp_from_ns(stamp_ns)
        assert data == serialize(expected)
        back = deserialize_message(data, MarkerArray)
        assert [m.header.stamp for m in back.markers] == [m.header.stamp
                                                           for m in expected.markers]


@pytest.mark.parametrize('label', ['', 'walking', 'ü-ß', 'x' * 1000])
def test_label_is_rclpys(label):
    data = action.label_cdr(label)
    assert data == serialize_message(action.label_message(label))
    assert deserialize_message(data, String).data == label


@pytest.mark.parametrize('scores', [np.array([0.1, 0.7, 0.2]), np.array([1.0]),
                                    np.array([np.nan, -0.0, np.inf, 1e-45]),
                                    np.arange(41, dtype=np.int64), np.float32([0.5] * 8)])
def test_scores_are_rclpys(scores):
    data = action.scores_cdr(scores)
    assert data == serialize(action.scores_message(scores))
    back = action.scores_from_message(deserialize_message(data, Float32MultiArray))
    np.testing.assert_array_equal(back, scores.astype(np.float32))


def test_bad_scores_raise_as_the_message_does():
    with pytest.raises(ValueError, match='non-empty 1-D numeric'):
        action.scores_cdr(np.zeros(0))


def test_a_template_takes_exactly_its_values():
    writer = CdrWriter()
    start = writer.float64s(np.zeros(3))
    template = CdrTemplate(writer, [], np.arange(3) + start // 8)
    with pytest.raises(ValueError, match='takes 3 values, got 2'):
        template.fill(stamps.stamp_from_ns(1), np.zeros(2))
