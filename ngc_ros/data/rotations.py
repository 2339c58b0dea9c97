"""Vectorised rotation conversions used by the exp-map datasets (H3.6M, CMU).

All functions take arrays with arbitrary leading (batch) dimensions: an exp-map
is ``(..., 3)``, a rotation matrix ``(..., 3, 3)``, a quaternion ``(..., 4)``
stored ``(w, x, y, z)``, Euler angles ``(..., 3)``.

Conventions follow the motion-prediction literature (Martinez et al. 2017,
``data_utils.py`` of *human-motion-prediction*, itself a port of the SRNN
Matlab code), so that errors computed here are comparable with published
tables:

* exp-map ``r = theta * axis`` maps to the usual Rodrigues matrix
  ``R = I + sin(theta) K + (1 - cos(theta)) K^2`` with ``K = skew(axis)``.
* Euler angles are those of the literature's ``rotmat2euler``:
  ``R = Rx(-e1) Ry(-e2) Rz(-e3)``, i.e. ``R^T = Rz(e3) Ry(e2) Rx(e1)``. The
  literature's forward kinematics multiplies row vectors (``x @ R``), so these
  are the ZYX angles of the rotation as it acts there. ``e2`` lies in
  ``[-pi/2, pi/2]``; at gimbal lock (``|R[0, 2]| = 1``) ``e3`` is set to 0, as in
  the original (whose ``e1`` there is wrong, see :func:`rotmat_to_euler`).
"""
from __future__ import annotations

import numpy as np

#: Below this angle (radians) the Taylor series replace sin(x)/x-type ratios.
_SMALL_ANGLE = 1e-6


class RotationShapeError(ValueError):
    """An array handed to a rotation conversion has the wrong trailing shape."""


def _check_trailing(array: np.ndarray, shape: tuple[int, ...], what: str) -> np.ndarray:
    """Return ``array`` as float64, raising if its trailing dimensions are not ``shape``."""
    array = np.asarray(array, dtype=np.float64)
    if array.ndim < len(shape) or array.shape[-len(shape):] != shape:
        raise RotationShapeError(
            f'{what} must have trailing shape {shape}, got an array of shape {array.shape}')
    return array


def skew(vectors: np.ndarray) -> np.ndarray:
    """Cross-product matrices: ``skew(v) @ u == cross(v, u)`` for ``v`` of shape ``(..., 3)``."""
    v = _check_trailing(vectors, (3,), 'vectors')
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def expmap_to_rotmat(expmaps: np.ndarray) -> np.ndarray:
    """Rodrigues' formula, ``(..., 3) -> (..., 3, 3)``, exact at zero and at pi.

    Written with the unnormalised skew matrix and the ratios
    ``sin(t)/t`` and ``(1 - cos(t))/t^2`` (Taylor series near 0), so no division
    by a vanishing angle occurs.
    """
    r = _check_trailing(expmaps, (3,), 'exp-maps')
    theta = np.linalg.norm(r, axis=-1)
    small = theta < _SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    theta2 = theta * theta
    sin_ratio = np.where(small, 1.0 - theta2 / 6.0, np.sin(safe) / safe)
    cos_ratio = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(safe)) / (safe * safe))
    k = skew(r)
    return (np.eye(3) + sin_ratio[..., None, None] * k
            + cos_ratio[..., None, None] * (k @ k))


def rotmat_to_quaternion(rotations: np.ndarray) -> np.ndarray:
    """Rotation matrices to unit quaternions ``(w, x, y, z)`` with ``w >= 0``.

    Shepperd's method: the largest of the four squared components is taken
    from the diagonal and the others from the off-diagonal sums, which keeps
    the conversion accurate for every angle, including near pi where the
    antisymmetric part used by the literature's ``rotmat2quat`` vanishes.
    """
    m = _check_trailing(rotations, (3, 3), 'rotation matrices')
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    # 4 * (w^2, x^2, y^2, z^2), each computed from the diagonal alone.
    four_sq = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                        1 - m00 + m11 - m22, 1 - m00 - m11 + m22], axis=-1)
    pivot = np.argmax(four_sq, axis=-1)
    # Row p holds 4 * q_p * q for the pivot component p.
    sums = np.stack([
        np.stack([four_sq[..., 0], m[..., 2, 1] - m[..., 1, 2],
                  m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], axis=-1),
        np.stack([m[..., 2, 1] - m[..., 1, 2], four_sq[..., 1],
                  m[..., 0, 1] + m[..., 1, 0], m[..., 0, 2] + m[..., 2, 0]], axis=-1),
        np.stack([m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0],
                  four_sq[..., 2], m[..., 1, 2] + m[..., 2, 1]], axis=-1),
        np.stack([m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0],
                  m[..., 1, 2] + m[..., 2, 1], four_sq[..., 3]], axis=-1),
    ], axis=-2)
    chosen = np.take_along_axis(sums, pivot[..., None, None], axis=-2)[..., 0, :]
    q = chosen / np.linalg.norm(chosen, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0, -q, q)


def quaternion_to_expmap(quaternions: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(w, x, y, z)`` to exp-maps with angle in ``[0, pi]``.

    ``q`` and ``-q`` give the same exp-map. Near the identity the ratio
    ``angle / |xyz|`` tends to ``2 / w`` and is taken from that limit.
    """
    q = _check_trailing(quaternions, (4,), 'quaternions')
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(q[..., :1] < 0, -q, q)
    w, xyz = q[..., 0], q[..., 1:]
    sin_half = np.linalg.norm(xyz, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, w)
    small = sin_half < _SMALL_ANGLE
    ratio = np.where(small, 2.0 / np.where(small, w, 1.0), angle / np.where(small, 1.0, sin_half))
    return xyz * ratio[..., None]


def rotmat_to_expmap(rotations: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` to exp-maps ``(..., 3)`` with angle in ``[0, pi]``."""
    return quaternion_to_expmap(rotmat_to_quaternion(rotations))


def rotmat_to_euler(rotations: np.ndarray) -> np.ndarray:
    """The literature's ``rotmat2euler``, vectorised: ``(..., 3, 3) -> (..., 3)``.

    Regular case: ``e2 = -asin(R02)``, ``e1 = atan2(R12, R22)``,
    ``e3 = atan2(R01, R00)`` (the original divides both atan2 arguments by
    ``cos(e2) > 0``, which does not change the result).

    Gimbal lock, ``|R02| >= 1``: ``e3 = 0`` and ``e2 = -sign(R02) pi/2`` as in
    the original, but ``e1 = atan2(-R02 R10, R11)``. The original reads ``e1``
    from ``atan2(R01, R02)``; ``R01`` is always 0 there, so it returned 0 or pi
    whatever the rotation (its angles do not reproduce the matrix). The branch
    needs ``R02`` exactly +-1, which recorded data practically never hits, so
    published errors are unaffected. The original tests ``== +-1``; ``>=`` also
    catches ``R02`` rounded just past one, where ``asin`` would return NaN.
    """
    m = _check_trailing(rotations, (3, 3), 'rotation matrices')
    r02 = m[..., 0, 2]
    locked = np.abs(r02) >= 1.0
    e2 = np.where(locked, -np.sign(r02) * np.pi / 2, -np.arcsin(np.clip(r02, -1.0, 1.0)))
    e1 = np.where(locked, np.arctan2(-r02 * m[..., 1, 0], m[..., 1, 1]),
                  np.arctan2(m[..., 1, 2], m[..., 2, 2]))
    e3 = np.where(locked, 0.0, np.arctan2(m[..., 0, 1], m[..., 0, 0]))
    return np.stack([e1, e2, e3], axis=-1)


def euler_to_rotmat(angles: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rotmat_to_euler`: ``R = Rx(-e1) Ry(-e2) Rz(-e3)``."""
    e = _check_trailing(angles, (3,), 'Euler angles')
    axes = np.eye(3)
    rx, ry, rz = (expmap_to_rotmat(-e[..., i, None] * axes[i]) for i in range(3))
    return rx @ ry @ rz


def expmap_to_euler(expmaps: np.ndarray) -> np.ndarray:
    """Exp-maps ``(..., 3)`` to the literature's Euler angles ``(..., 3)``."""
    return rotmat_to_euler(expmap_to_rotmat(expmaps))
