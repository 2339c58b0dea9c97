"""How fast a body travels over the floor across its observed window.

The taxonomy defines walking by travel: the ground truth's rule calls a frame
``walking`` where the pelvis moves faster than 0.3 m/s (:mod:`ngc_ros.data.motion_segments`).
The label filter takes the same physical witness at every tick
(:class:`~ngc_ros.core.label_filter.LabelFilterSettings` ``travel_speed``): the root
joint's displacement from the window's first frame to its newest, in the floor plane of
the input's frame turned z-up, over the time between them. The window is the resampled
one the network sees (τ frames a model period apart), so the measure needs no state of
its own and is what the node, offline replay and the studies compute alike.
"""
from __future__ import annotations

import numpy as np


def floor_speed(window: np.ndarray, root: int, to_z_up: np.ndarray,
                period_s: float) -> float:
    """Speed (m/s) of joint ``root`` over the floor across ``window`` (tau, N, 3) of
    frames ``period_s`` apart, in input coordinates that ``to_z_up`` (3, 3) turns z-up;
    NaN for a window of one frame or a non-finite root."""
    if len(window) < 2:
        return float('nan')
    moved = to_z_up @ (np.asarray(window[-1, root], dtype=np.float64)
                       - np.asarray(window[0, root], dtype=np.float64))
    return float(np.hypot(moved[0], moved[1]) / ((len(window) - 1) * period_s))
