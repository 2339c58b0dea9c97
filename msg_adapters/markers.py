"""visualization_msgs/MarkerArray of a predicted skeleton, for RViz and Foxglove.

One array per prediction of one body, in this order:

1. a ``DELETEALL`` marker, so bones of an earlier, longer or now-vanished
   prediction do not linger in the display subscribed to this array's topic;
2. the observed (newest input) skeleton, namespace ``<ns>/body_<id>/observed``;
3. one ``LINE_LIST`` per horizon step k, namespace ``<ns>/body_<id>/predicted``,
   id k, whose colour alpha fades linearly from near to far future.

Bones are drawn from (child, parent) joint-index pairs. All markers carry the
stamp of the newest input frame (not future stamps, so that TF lookups for the
marker frame succeed) and a lifetime so they expire if the node stops.
"""

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from msg_adapters.stamps import duration_from_seconds, make_header
from msg_adapters.xyz import as_xyz_array, points_from_xyz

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


def skeleton_markers(
    future: np.ndarray,
    observed: np.ndarray | None,
    edges: Sequence[tuple[int, int]],
    stamp_ns: int,
    frame_id: str,
    body_id: int,
    style: SkeletonMarkerStyle = SkeletonMarkerStyle(),
) -> MarkerArray:
    """Return the marker array of one body's prediction (see module docstring).

    ``future`` is (H, N, 3), ``observed`` (N, 3) or None to draw only the
    prediction, ``edges`` (child, parent) pairs of joint indices in [0, N).
    Raises ValueError on mismatching shapes or out-of-range edge indices.
    """
    motion = as_xyz_array(future, ('H', 'N'), 'future')
    bones = _bone_indices(edges, motion.shape[1])

    def header() -> Header:  # a fresh one per marker: no aliasing between markers
        return make_header(stamp_ns, frame_id)

    body_ns = f'{style.namespace}/body_{body_id}'
    markers = [Marker(header=header(), ns=body_ns, action=Marker.DELETEALL)]
    if observed is not None:
        now = as_xyz_array(observed, ('N',), 'observed')
        if now.shape[0] != motion.shape[1]:
            raise ValueError(f'observed has {now.shape[0]} joints, future {motion.shape[1]}')
        markers.append(_bone_marker(header(), f'{body_ns}/observed', 0, now[bones],
                                    (*style.observed_rgb, style.nearest_alpha), style))
    alphas = np.linspace(style.nearest_alpha, style.farthest_alpha, len(motion))
    markers.extend(
        _bone_marker(header(), f'{body_ns}/predicted', k, step[bones],
                     (*style.predicted_rgb, float(alpha)), style)
        for k, (step, alpha) in enumerate(zip(motion, alphas, strict=True)))
    return MarkerArray(markers=markers)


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


def _bone_marker(header: Header, namespace: str, marker_id: int, ends: np.ndarray,
                 rgba: tuple[float, float, float, float],
                 style: SkeletonMarkerStyle) -> Marker:
    """Return one LINE_LIST marker whose consecutive point pairs are bone ends."""
    marker = Marker(header=header, ns=namespace, id=marker_id, type=Marker.LINE_LIST,
                    action=Marker.ADD, points=points_from_xyz(ends),
                    color=ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]),
                    lifetime=duration_from_seconds(style.lifetime_s))
    marker.scale.x = style.line_width_m
    return marker
