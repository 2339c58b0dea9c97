"""Validation and conversion of xyz coordinate arrays for the message adapters.

Messages store 3D points as objects with ``x, y, z`` fields (geometry_msgs
Point, Vector3); the rest of ngc_ros uses float64 arrays whose last axis is xyz.
Finiteness is deliberately not checked here: rejecting NaN is the core's job.
"""

from collections.abc import Iterable
from typing import Protocol

import numpy as np
from geometry_msgs.msg import Point


class HasXYZ(Protocol):
    """Any message with float ``x, y, z`` fields (Point, Vector3, ...)."""

    x: float
    y: float
    z: float


def as_xyz_array(values: object, axes: tuple[str, ...], what: str) -> np.ndarray:
    """Return ``values`` as a float64 array of shape ``(*axes, 3)``.

    ``axes`` names the leading axes for the error message, e.g.
    ``as_xyz_array(j, ('N',), 'joints')`` demands shape (N, 3) and otherwise
    raises ``ValueError: joints must have shape (N, 3), got (4,)``.
    """
    try:
        array = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ValueError(f'{what} must be a numeric array: {error}') from error
    if array.ndim != len(axes) + 1 or array.shape[-1] != 3:
        expected = ', '.join((*axes, '3'))
        raise ValueError(f'{what} must have shape ({expected}), got {array.shape}')
    return array


def points_from_xyz(xyz: np.ndarray) -> list[Point]:
    """Return one geometry_msgs/Point per row of an (N, 3) array."""
    return [Point(x=x, y=y, z=z) for x, y, z in xyz.tolist()]


def xyz_from_points(points: Iterable[HasXYZ]) -> np.ndarray:
    """Return an (N, 3) float64 array from messages with ``x, y, z`` fields."""
    return np.array([(p.x, p.y, p.z) for p in points], dtype=np.float64).reshape(-1, 3)
