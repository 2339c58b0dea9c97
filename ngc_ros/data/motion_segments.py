"""Where a walking recording walks and where it stands: ground truth from the motion itself.

A clip labelled ``walk`` as a whole often starts and ends standing (CMU 131_01: start,
walk, stop). Scoring a label against ``walk`` on its standing seconds would count a right
``still`` as wrong, and no delay after a real stop could be measured. The rule here is
kinematic and fixed: the pelvis' horizontal speed, averaged over a centred window of
:data:`WINDOW_S`, is walking above :data:`WALKING_SPEED_M_S` and still below it (a slow
stroll is ~0.5 m/s, shuffling on the spot ~0.1-0.2); the shortest stretch flips until
none is shorter than :data:`SHORTEST_S`.
"""
from __future__ import annotations

import numpy as np

#: Horizontal pelvis speed (m/s), averaged over the window, above which a person walks.
WALKING_SPEED_M_S = 0.3
WINDOW_S = 1.0
#: A stretch shorter than this joins the one before it (the first: the one after it).
SHORTEST_S = 0.5


def locomotion_mask(positions: np.ndarray, fps: float, root: int = 0) -> np.ndarray:
    """Per frame of ``positions (T, J, 3)`` (z up) at ``fps``: whether the person walks,
    i.e. the root's windowed horizontal speed exceeds :data:`WALKING_SPEED_M_S`, with
    every stretch shorter than :data:`SHORTEST_S` flipped."""
    path = np.asarray(positions, dtype=np.float64)[:, root, :2]
    if len(path) < 2:
        return np.zeros(len(path), dtype=bool)
    speed = np.linalg.norm(np.diff(path, axis=0), axis=1) * fps
    half = max(1, int(round(WINDOW_S * fps / 2)))
    padded = np.pad(speed, half, mode='edge')
    kernel = np.ones(2 * half + 1) / (2 * half + 1)
    smooth = np.convolve(padded, kernel, mode='valid')[:len(speed)]
    moving = np.concatenate([[smooth[0]], smooth]) > WALKING_SPEED_M_S
    while True:
        runs = equal_runs(moving)
        lengths = [end - start for start, end in runs]
        shortest = int(np.argmin(lengths))
        if len(runs) == 1 or lengths[shortest] >= SHORTEST_S * fps:
            return moving
        start, end = runs[shortest]
        moving[start:end] = not moving[start]


def locomotion_segments(positions: np.ndarray, fps: float, walking: str, still: str,
                        root: int = 0) -> tuple[tuple[float, str], ...]:
    """(start s, label) of each stretch of ``positions (T, J, 3)`` (z up) at ``fps``:
    ``walking`` where :func:`locomotion_mask` holds, else ``still``; the first stretch
    starts at 0."""
    moving = locomotion_mask(positions, fps, root)
    if len(moving) < 2:
        return ((0.0, still),)
    return tuple((float(start / fps), walking if moving[start] else still)
                 for start, _ in equal_runs(moving))


def equal_runs(values: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of each run of equal values (flags, class indices or label names), in
    order."""
    values = np.asarray(values)
    edges = np.flatnonzero(values[1:] != values[:-1]) + 1
    bounds = np.concatenate([[0], edges, [len(values)]])
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
