"""Recognising frames a tracker sends for a body it has lost.

Kinect-class trackers (Kinect v2, Azure Kinect) and the NTU RGB+D files write zeros
for the joints, or the whole body, they do not track; some trackers instead pile every
joint onto one point. Such a frame is no pose: fed to the model it reads as a human
folded into the sensor's origin, and the prediction that comes out is meaningless.
A joint within ``ORIGIN_TOLERANCE_M`` of the origin on every axis counts as "at the
origin": a real joint cannot be there, the sensor is.
"""
from __future__ import annotations

import numpy as np

#: A joint this close to (0, 0, 0) on every axis is taken as the tracker's "no joint" zero.
ORIGIN_TOLERANCE_M = 1e-3


def is_untracked(joints: np.ndarray, origin_fraction: float, min_extent_m: float) -> bool:
    """Whether joints (N, 3) are a lost body rather than a pose.

    True when at least ``origin_fraction`` of the joints sit at the origin, or when all
    joints lie within a box whose diagonal is shorter than ``min_extent_m`` (collapsed
    to one point; no human, however curled up, is that small).
    """
    at_origin = np.abs(joints).max(axis=1) < ORIGIN_TOLERANCE_M
    if at_origin.mean() >= origin_fraction:
        return True
    extent = joints.max(axis=0) - joints.min(axis=0)
    return bool(np.linalg.norm(extent) < min_extent_m)
