"""visualization_msgs/MarkerArray of a predicted skeleton, for RViz and Foxglove.

One array per prediction of one body, in this order:

1. a ``DELETEALL`` marker, so bones of an earlier, longer or now-vanished
   prediction do not linger in the display subscribed to this array's topic;
2. the observed (newest input) skeleton, namespace ``<ns>/body_<id>/observed``;
3. one ``LINE_LIST`` per horizon step k, namespace ``<ns>/body_<id>/predicted``,
   id k, whose colour alpha fades linearly from near to far future;
4. with bounds, one translucent ``SPHERE`` per joint at the farthest step, namespace
   ``<ns>/body_<id>/bounds``, id j, centred on the predicted joint, its diameter twice
   the joint's bound there: where the joint will be with the bounds' coverage.

Bones are drawn from (child, parent) joint-index pairs. All markers carry the
stamp of the newest input frame (not future stamps, so that TF lookups for the
marker frame succeed) and a lifetime so they expire if the node stops.
"""

import functools
import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Duration, Time
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import Marker, MarkerArray

from msg_adapters.cdr import CdrTemplate, CdrWriter
from msg_adapters.stamps import duration_from_seconds, stamp_from_ns
from msg_adapters.xyz import as_xyz_array

RGB = tuple[float, float, float]


@dataclass(frozen=True)
class SkeletonMarkerStyle:
    """How predicted and observed skeletons look."""

    namespace: str = 'ngc'
    line_width_m: float = 0.02
    observed_rgb: RGB = (0.1, 0.6, 1.0)
    predicted_rgb: RGB = (1.0, 0.45, 0.0)
    nearest_alpha: float = 1.0
    farthest_alpha: float = 0.15
    lifetime_s: float = 0.5
    #: Draw the bounds' spheres (when the prediction has bounds).
    bounds: bool = True
    bounds_rgba: tuple[float, float, float, float] = (1.0, 0.45, 0.0, 0.2)


def skeleton_markers_cdr(
    future: np.ndarray,
    observed: np.ndarray | None,
    edges: Sequence[tuple[int, int]],
    stamp_ns: int,
    frame_id: str,
    body_id: int,
    style: SkeletonMarkerStyle = SkeletonMarkerStyle(),
    bounds: np.ndarray | None = None,
) -> bytes:
    """Return the serialised marker array of one body's prediction (see module docstring).

    The wire form, written straight from the arrays (see :mod:`msg_adapters.cdr`).
    ``future`` is (H, N, 3), ``observed`` (N, 3) or None to draw only the
    prediction, ``edges`` (child, parent) pairs of joint indices in [0, N), ``bounds``
    (H, N) radii in metres or None (no spheres; none either unless ``style.bounds``).
    Raises ValueError on mismatching shapes or out-of-range edge indices.
    """
    motion = as_xyz_array(future, ('H', 'N'), 'future')
    bones = _bone_indices(edges, motion.shape[1])
    values = [motion[:, bones].reshape(-1)]  # bone ends per line marker, in marker order
    if observed is not None:
        now = as_xyz_array(observed, ('N',), 'observed')
        if now.shape[0] != motion.shape[1]:
            raise ValueError(f'observed has {now.shape[0]} joints, future {motion.shape[1]}')
        values.insert(0, now[bones].reshape(-1))
    spheres = 0
    if bounds is not None and style.bounds:
        radii = np.asarray(bounds, dtype=np.float64)
        if radii.shape != motion.shape[:2]:
            raise ValueError(f'bounds have shape {radii.shape}, the future {motion.shape[:2]}')
        # per sphere: its centre, then its scale (the diameter on each axis)
        values.append(np.concatenate([motion[-1], np.repeat(2.0 * radii[-1, :, None], 3,
                                                            axis=1)], axis=1).reshape(-1))
        spheres = motion.shape[1]
    template = _markers_template(frame_id, body_id, style, len(bones), len(motion),
                                 observed is not None, spheres)
    return template.fill(stamp_from_ns(stamp_ns), np.concatenate(values))


@functools.lru_cache(maxsize=64)
def _markers_template(frame_id: str, body_id: int, style: SkeletonMarkerStyle, ends: int,
                      horizon: int, with_observed: bool, spheres: int) -> CdrTemplate:
    """The marker array at stamp 0 with every bone end at the origin, and where they go.

    ``ends`` is the number of bone ends per line list (twice the bones); every marker's
    header is a stamp slot, and the slots of the line lists' points follow marker order,
    then per bound sphere (``spheres`` of them) its position and its scale.
    """
    body_ns = f'{style.namespace}/body_{body_id}'
    lines = []  # (namespace, id, rgba) of each line list
    if with_observed:
        lines.append((f'{body_ns}/observed', 0, (*style.observed_rgb, style.nearest_alpha)))
    alphas = np.linspace(style.nearest_alpha, style.farthest_alpha, horizon)
    lines.extend((f'{body_ns}/predicted', k, (*style.predicted_rgb, alpha))
                 for k, alpha in enumerate(alphas))
    header = CdrWriter()  # one header for all markers, serialised once
    header.header(Time(), frame_id)
    shared = header.payload()
    lifetime = duration_from_seconds(style.lifetime_s)
    origins = np.zeros((ends, 3))
    writer = CdrWriter()
    writer.uint32(1 + len(lines) + spheres)
    stamps = [_write_marker(writer, shared, body_ns, 0, Marker.ARROW, Marker.DELETEALL, 0.0,
                            _NO_COLOR, Duration(), _NO_POINTS)[0]]
    slots = []
    for namespace, marker_id, rgba in lines:
        stamp, _, points = _write_marker(writer, shared, namespace, marker_id,
                                         Marker.LINE_LIST, Marker.ADD, style.line_width_m,
                                         rgba, lifetime, origins)
        stamps.append(stamp)
        slots.append(points // 8 + np.arange(origins.size))
    for joint in range(spheres):
        stamp, pose, _ = _write_marker(writer, shared, f'{body_ns}/bounds', joint,
                                       Marker.SPHERE, Marker.ADD, 0.0, style.bounds_rgba,
                                       lifetime, _NO_POINTS)
        stamps.append(stamp)
        slots.append(pose // 8 + _SPHERE_SLOTS)
    return CdrTemplate(writer, stamps, np.concatenate(slots) if slots else np.empty(0))


def skeleton_markers(
    future: np.ndarray,
    observed: np.ndarray | None,
    edges: Sequence[tuple[int, int]],
    stamp_ns: int,
    frame_id: str,
    body_id: int,
    style: SkeletonMarkerStyle = SkeletonMarkerStyle(),
    bounds: np.ndarray | None = None,
) -> MarkerArray:
    """Return the marker array of one body's prediction: :func:`skeleton_markers_cdr`, decoded.

    Raises ValueError as :func:`skeleton_markers_cdr` does.
    """
    return deserialize_message(skeleton_markers_cdr(
        future, observed, edges, stamp_ns, frame_id, body_id, style, bounds), MarkerArray)


def _bone_indices(edges: Sequence[tuple[int, int]], joint_count: int) -> np.ndarray:
    """Return edges flattened to LINE_LIST order [c0, p0, c1, p1, ...], validated."""
    pairs = np.asarray(edges, dtype=np.int64)
    if pairs.size == 0:
        return np.empty(0, dtype=np.int64)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f'edges must be (child, parent) pairs, got shape {pairs.shape}')
    if pairs.min() < 0 or pairs.max() >= joint_count:
        raise ValueError(f'edge joint indices must lie in [0, {joint_count}), '
                         f'got {pairs.min()}..{pairs.max()}')
    return pairs.reshape(-1)


# Runs of fixed-size Marker fields, each field at a multiple of its size: id, type and
# action; pose (position xyz, orientation xyzw), scale, color rgba, lifetime (sec,
# nanosec) and frame_locked.
_ID_TYPE_ACTION = struct.Struct('<3i')
_POSE_TO_FRAME_LOCKED = struct.Struct('<7d3d4fiI?')
_IDENTITY_POSE = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
#: A sphere's float64 slots from the start of its pose: position x y z, scale x y z.
_SPHERE_SLOTS = np.array([0, 1, 2, 7, 8, 9])
_NO_COLOR = (0.0, 0.0, 0.0, 0.0)
_NO_POINTS = np.zeros((0, 3))


def _empty_marker_tail() -> bytes:
    """The Marker fields after ``points``, all empty: colors up to mesh_use_embedded_materials."""
    tail = CdrWriter()
    tail.uint32(0)  # colors
    tail.string('')  # texture_resource
    tail.header(Time(), '')  # texture: an empty sensor_msgs/CompressedImage
    tail.string('')
    tail.uint32(0)
    tail.uint32(0)  # uv_coordinates
    tail.string('')  # text
    tail.string('')  # mesh_resource
    tail.string('')  # mesh_file: an empty visualization_msgs/MeshFile
    tail.uint32(0)
    tail.boolean(False)  # mesh_use_embedded_materials
    return tail.payload()


_EMPTY_MARKER_TAIL = _empty_marker_tail()  # no field above 4-byte alignment: fits any 4k offset


def _write_marker(writer: CdrWriter, header: bytes, namespace: str, marker_id: int,
                  marker_type: int, action: int, line_width_m: float,
                  rgba: tuple[float, ...], lifetime: Duration, points: np.ndarray
                  ) -> tuple[int, int]:
    """Append one Marker at the identity pose, ``header`` a serialised std_msgs/Header.

    ``points`` is (K, 3); the fields not named here stay empty, as in ``Marker()``.
    Returns where its header (stamp first), its pose (then its scale) and its first
    point start (see :meth:`CdrWriter.put`).
    """
    stamp = writer.put(header, 4)
    writer.string(namespace)
    writer.put(_ID_TYPE_ACTION.pack(marker_id, marker_type, action), 4)
    pose = writer.put(_POSE_TO_FRAME_LOCKED.pack(*_IDENTITY_POSE, line_width_m, 0.0, 0.0,
                                                 *rgba, lifetime.sec, lifetime.nanosec,
                                                 False), 8)
    writer.uint32(len(points))
    first_point = writer.float64s(points)
    writer.put(_EMPTY_MARKER_TAIL, 4)
    return stamp, pose, first_point
