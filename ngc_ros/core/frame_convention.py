"""The input's axis convention, turned into REP-103's: right-handed, z up.

Trackers publish in whatever frame their SDK uses. What the body-centred frame of the
core needs to know about it is two things: which axis (and which sign of it) points up,
against gravity, and whether the axes are right- or left-handed. With the wrong up axis
the model sees a person lying down; with the wrong handedness it sees a mirror image, whose
left arm moves like a right arm.

:func:`to_z_up` gives the fixed 3x3 matrix ``C`` with ``C @ p`` = the point in a
right-handed frame whose z is up: a rotation for a right-handed input, a rotation and one
mirror for a left-handed one. Common conventions:

=============================================================  ==========  ==========
input frame                                                    up_axis     handedness
=============================================================  ==========  ==========
REP-103 body or world frame (x forward, y left, z up)          ``z``       ``right``
camera optical frame, REP-103's ``*_optical_frame`` (x right,  ``-y``      ``right``
y down, z forward): OpenCV, MediaPipe world landmarks, ZED
``IMAGE``, the Azure Kinect ROS driver's ``depth_camera_link``
Kinect v2 camera space / NTU RGB+D, OpenGL, ZED                ``y``       ``right``
``RIGHT_HANDED_Y_UP``
Unity, ZED ``LEFT_HANDED_Y_UP``                                ``y``       ``left``
Unreal Engine, ZED ``LEFT_HANDED_Z_UP``                        ``z``       ``left``
=============================================================  ==========  ==========
"""
from __future__ import annotations

import numpy as np

UP_AXES = ('x', 'y', 'z', '-x', '-y', '-z')
HANDEDNESS = ('right', 'left')


def to_z_up(up_axis: str, handedness: str = 'right') -> np.ndarray:
    """The matrix ``C`` (orthogonal, float64) taking input coordinates to a right-handed z-up frame.

    For up axis ``k`` with sign ``s`` the new axes are (e_{k+1}, s e_{k+2}, s e_k) in input
    coordinates (indices mod 3): a cyclic permutation for a positive axis, so x/y/z up give
    the permutations the body frame has always used, and the optical frame (``-y``) gives
    REP-103's optical -> body rotation (x <- z, y <- -x, z <- -y). A left-handed input has
    its new y negated as well, which makes it right-handed without moving the up axis.
    Raises ValueError for an unknown axis or handedness.
    """
    if up_axis not in UP_AXES:
        raise ValueError(f'up_axis must be one of {", ".join(UP_AXES)} (got {up_axis!r})')
    if handedness not in HANDEDNESS:
        raise ValueError(f'handedness must be one of {", ".join(HANDEDNESS)} '
                         f'(got {handedness!r})')
    sign = -1.0 if up_axis.startswith('-') else 1.0
    k = 'xyz'.index(up_axis[-1])
    eye = np.eye(3)
    lateral_sign = sign * (-1.0 if handedness == 'left' else 1.0)
    return np.stack((eye[(k + 1) % 3], lateral_sign * eye[(k + 2) % 3], sign * eye[k]))
