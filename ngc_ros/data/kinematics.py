"""Forward kinematics on a parent array, rotation sequences and the Y-up -> Z-up change.

Shared by the BVH and ASF/AMC readers and the synthetic motion generator.
Rotation matrices act on column vectors (``v' = R @ v``).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ngc_ros.data.layouts import topological_order

_AXIS_INDEX = {'X': 0, 'Y': 1, 'Z': 2}


def axis_rotation(axis: str, angles: np.ndarray) -> np.ndarray:
    """Rotations by ``angles`` (radians, any shape S) about ``axis`` 'X', 'Y' or 'Z': S + (3, 3)."""
    index = _AXIS_INDEX[axis.upper()]
    angles = np.asarray(angles, dtype=np.float64)
    cos, sin = np.cos(angles), np.sin(angles)
    out = np.zeros(angles.shape + (3, 3))
    a, b = (index + 1) % 3, (index + 2) % 3  # the rotation turns axis a towards b
    out[..., index, index] = 1.0
    out[..., a, a] = cos
    out[..., b, b] = cos
    out[..., b, a] = sin
    out[..., a, b] = -sin
    return out


def rotation_sequence(angles: np.ndarray, axes: Sequence[str]) -> np.ndarray:
    """Product ``R(axes[0], angles[..., 0]) @ R(axes[1], angles[..., 1]) @ ...``.

    This is the intrinsic reading of ``axes`` (each rotation about the axes
    already turned by the ones before it), as BVH channels are defined; the
    extrinsic reading of the same axes is ``rotation_sequence`` of the reversed
    axes and angles. ``angles`` has shape ``(..., len(axes))``; an empty
    sequence gives identities.
    """
    angles = np.asarray(angles, dtype=np.float64)
    if angles.shape[-1] != len(axes):
        raise ValueError(f'{len(axes)} axes {"".join(axes)!r} but angles of shape {angles.shape}')
    result = np.broadcast_to(np.eye(3), angles.shape[:-1] + (3, 3)).copy()
    for i, axis in enumerate(axes):
        result = result @ axis_rotation(axis, angles[..., i])
    return result


def forward_kinematics(parents: Sequence[int], translations: np.ndarray,
                       rotations: np.ndarray) -> np.ndarray:
    """Global joint positions ``(..., J, 3)`` of a joint tree.

    Each joint *j* has a local ``translations[..., j, :]`` (its offset from its
    parent, in the parent's frame; for a root, its position) and a local
    ``rotations[..., j, :, :]`` (which turns its children). With ``G`` the
    global rotations: ``G_j = G_parent @ R_j`` and
    ``p_j = p_parent + G_parent @ t_j``. ``translations`` may omit leading
    dimensions that ``rotations`` has (e.g. fixed offsets ``(J, 3)``).
    """
    rotations = np.asarray(rotations, dtype=np.float64)
    translations = np.broadcast_to(np.asarray(translations, dtype=np.float64),
                                   rotations.shape[:-1])
    global_rotations = np.empty_like(rotations)
    positions = np.empty(rotations.shape[:-1])
    for joint in topological_order(parents):
        parent = parents[joint]
        if parent < 0:
            global_rotations[..., joint, :, :] = rotations[..., joint, :, :]
            positions[..., joint, :] = translations[..., joint, :]
            continue
        parent_rotation = global_rotations[..., parent, :, :]
        global_rotations[..., joint, :, :] = parent_rotation @ rotations[..., joint, :, :]
        positions[..., joint, :] = positions[..., parent, :] + np.einsum(
            '...ij,...j->...i', parent_rotation, translations[..., joint, :])
    return positions


def y_up_to_z_up(points: np.ndarray) -> np.ndarray:
    """Points ``(..., 3)`` from a Y-up mocap frame to the package's REP-103 frame.

    BVH and ASF/AMC (CMU) and the Kinect camera frame are right-handed and
    Y-up; a CMU subject in its rest pose faces +Z with its left side towards
    +X. REP-103 is x forward, y left, z up. The change is the proper rotation
    ``(x, y, z) -> (z, x, y)``: source Z becomes x (forward), source X becomes y
    (left), source Y becomes z (up). No axis is mirrored.
    """
    points = np.asarray(points, dtype=np.float64)
    if points.shape[-1] != 3:
        raise ValueError(f'points must have shape (..., 3), got {points.shape}')
    return points[..., [2, 0, 1]]
