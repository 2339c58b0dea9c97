"""Pose normalisation around the model: a per-window body-centred frame.

Each observed window is expressed relative to the root joint of its newest
frame and, optionally, turned about the gravity axis so that the hip line
points along the body's lateral axis (x forward, y left, up = the gravity
axis, as in REP-103). Predictions are mapped back with the inverse, so the
output does not depend on where the human stands in the sensor frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

AXES = {'x': 0, 'y': 1, 'z': 2}


@dataclass(frozen=True)
class BodyFrame:
    """A rigid transform: body = rotation @ (world - origin)."""

    origin: np.ndarray     # (3,)
    rotation: np.ndarray   # (3, 3), rows are the body axes in world coordinates

    def to_body(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 3) -> body-frame points."""
        return (points - self.origin) @ self.rotation.T

    def to_world(self, points: np.ndarray) -> np.ndarray:
        """Body-frame points (..., 3) -> world points."""
        return points @ self.rotation + self.origin


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` of two 3-vectors, bit for bit, without its ~20 us of array set-up.

    The same products and differences, each rounded once, in the same order
    (``a1 b2 - a2 b1``, ...), on Python floats; the core computes one per tick.
    """
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


def up_vector(up_axis: str) -> np.ndarray:
    """Unit vector of a named gravity axis."""
    if up_axis not in AXES:
        raise ValueError(f"up_axis must be 'x', 'y' or 'z' (got {up_axis!r})")
    v = np.zeros(3)
    v[AXES[up_axis]] = 1.0
    return v


def body_frame(window: np.ndarray, heading_joints: tuple[int, int, int], up_axis: str = 'z',
               canonical_heading: bool = True) -> BodyFrame:
    """The body frame of a window (T, N, 3) from its newest frame.

    Origin: the root joint. The body frame is always x forward, y left, z up,
    whatever the input's gravity axis: rows (forward, lateral, up) with
    lateral = right hip -> left hip projected on the horizontal plane and
    forward = lateral x up. Without ``canonical_heading`` (or with a
    degenerate hip line) the heading is left as it is and the axes are only
    permuted so that the gravity axis becomes z.
    """
    root, left, right = heading_joints
    newest = window[-1]
    up = up_vector(up_axis)
    k = AXES[up_axis]
    rotation = np.eye(3)[[(k + 1) % 3, (k + 2) % 3, k]]
    if canonical_heading:
        lateral = newest[left] - newest[right]
        lateral = lateral - lateral.dot(up) * up
        norm = np.linalg.norm(lateral)
        if norm > 1e-6:
            lateral = lateral / norm
            rotation = np.stack((cross3(lateral, up), lateral, up))
    return BodyFrame(origin=newest[root].astype(np.float64).copy(), rotation=rotation)


def input_body_frame(window: np.ndarray, heading_joints: tuple[int, int, int],
                     to_z_up: np.ndarray, canonical_heading: bool = True) -> BodyFrame:
    """:func:`body_frame` of a window given in any input frame, as a transform of its points.

    ``to_z_up`` (:func:`ngc_ros.core.frame_convention.to_z_up`) takes input coordinates to
    a right-handed z-up frame, where the body frame is found; the result maps input points
    straight to the body frame and back (its rotation includes ``to_z_up``, a mirror too
    for a left-handed input), so predictions return in the input's own frame.
    """
    if np.array_equal(to_z_up, np.eye(3)):
        return body_frame(window, heading_joints, 'z', canonical_heading)
    z_up = body_frame(window[-1:] @ to_z_up.T, heading_joints, 'z', canonical_heading)
    return BodyFrame(origin=window[-1, heading_joints[0]].astype(np.float64),
                     rotation=z_up.rotation @ to_z_up)
