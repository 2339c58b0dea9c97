"""Other people's ways of walking: knees bent, trunk leant, hands held in front.

The mocap releases' performers walk upright with their arms swinging, while people in a
work cell walk with their knees bent and the trunk leant forward (stooped, tired, on
their way to pick something up) and carry things with both hands in front of the waist.
The people benchmark (:mod:`ngc_ros.evaluation.people_benchmark`) streams the test
subject's walks restyled so, to measure whether the default model says ``walking`` for
a walk it has seen in no such style (none of these is in its training data).

:func:`restyle` turns one clip on the NTU/Kinect-v2 25-joint layout (metres, z up) into
such a person doing the same thing, by geometry on the joint positions, every bone
keeping its length:

* :func:`bend_knees`: everything above the hips lowered by a drop, the feet where they
  were, each knee re-solved by two-bone inverse kinematics in the plane it bent in;
* :func:`lean_trunk`: the joints above the pelvis turned forward about the hip line;
* :func:`hold_arms`: upper arms hanging forward, elbows bent, forearms pointing ahead and
  inward to a carrying pose that follows the trunk, the arms' own swing gone.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.data.layouts import get_layout

LAYOUT = 'ntu-25'
SIDES = ('Left', 'Right')
#: Each leg from the hip down: the knee is re-solved, the ankle and foot stay.
LEG = ('Hip', 'Knee', 'Ankle', 'Foot')
#: Each arm from the shoulder out, with the thumb hanging from the wrist.
ARM = ('Shoulder', 'Elbow', 'Wrist', 'Hand', 'HandTip')
#: A knee closer than this to its hip-ankle line is a straight leg: it bends forward.
STRAIGHT_M = 0.01


@dataclass(frozen=True)
class WalkingStyle:
    """One person's way of walking: how far the pelvis drops, how far the trunk leans, how
    the arms are held (or not: the clip's own arm motion)."""

    knee_drop: float
    """Pelvis lowered by this fraction of the clip's median hip-to-ankle distance."""
    lean_rad: float
    """Forward turn of everything above the pelvis."""
    upper_arm_rad: float | None = None
    """Held arms: upper arm forward of hanging straight down (None: arms as recorded)."""
    elbow_rad: float = 1.4
    """Held arms: the elbow's bend (pi/2: forearm at a right angle to the upper arm), in
    the plane of the forearm's heading."""
    inward_rad: float = 0.3
    """Held arms: the forearm's turn towards the body's midline (0 straight ahead)."""


def _unit(v: np.ndarray) -> np.ndarray:
    """``v (..., 3)`` scaled to unit length (a zero vector stays near zero)."""
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def _index(*names: str) -> list[int]:
    """The NTU-25 indices of ``names``."""
    layout = get_layout(LAYOUT)
    return [layout.index(name) for name in names]


def trunk_axes(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame of ``positions (T, 25, 3)``: the trunk's (forward, left, up) unit vectors,
    up from the pelvis to the shoulder line, left along the hip line made orthogonal."""
    base, top, hip_l, hip_r = _index('SpineBase', 'SpineShoulder', 'HipLeft', 'HipRight')
    up = _unit(positions[:, top] - positions[:, base])
    left = positions[:, hip_l] - positions[:, hip_r]
    left = _unit(left - np.sum(left * up, axis=-1, keepdims=True) * up)
    return np.cross(left, up), left, up


def solve_knee(hip: np.ndarray, ankle: np.ndarray, thigh: np.ndarray, shin: np.ndarray,
               bend: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Knee positions (T, 3) at ``thigh`` from ``hip`` and ``shin`` from ``ankle`` (T,),
    on the side of the hip-ankle line that ``bend`` (T, 3) points to (``fallback`` where
    ``bend`` lies along the line). Where the ankle is out of reach the leg is straight,
    the knee on the line at ``thigh``."""
    reach = ankle - hip
    u = _unit(reach)
    d = np.clip(np.linalg.norm(reach, axis=-1), np.abs(thigh - shin) + 1e-6, thigh + shin)
    along = (thigh ** 2 - shin ** 2 + d ** 2) / (2 * d)
    height = np.sqrt(np.maximum(thigh ** 2 - along ** 2, 0.0))
    across = bend - np.sum(bend * u, axis=-1, keepdims=True) * u
    flat = np.linalg.norm(across, axis=-1, keepdims=True) < 1e-3
    across = np.where(flat, fallback - np.sum(fallback * u, axis=-1, keepdims=True) * u,
                      across)
    return hip + along[:, None] * u + height[:, None] * _unit(across)


def across_line(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(T, 3) the offset of ``point`` from the line through ``start`` and ``end``."""
    u = _unit(end - start)
    v = point - start
    return v - np.sum(v * u, axis=-1, keepdims=True) * u


def bend_knees(positions: np.ndarray, drop: float) -> np.ndarray:
    """``positions (T, 25, 3)`` with every joint but the legs' lower parts lowered by
    ``drop`` metres (z up), the ankles and feet kept, the knees re-solved: each on the side
    of its hip-ankle line it was recorded on, forward where the leg was (nearly) straight."""
    out = np.array(positions, dtype=np.float64)
    legs = set(_index(*(f'{part}{side}' for side in SIDES for part in LEG[1:])))
    upper = [j for j in range(out.shape[1]) if j not in legs]
    out[:, upper, 2] -= drop
    forward = trunk_axes(positions)[0]
    for side in SIDES:
        hip, knee, ankle = _index(f'Hip{side}', f'Knee{side}', f'Ankle{side}')
        thigh = np.linalg.norm(positions[:, knee] - positions[:, hip], axis=-1)
        shin = np.linalg.norm(positions[:, ankle] - positions[:, knee], axis=-1)
        bent = across_line(positions[:, knee], positions[:, hip], positions[:, ankle])
        straight = np.linalg.norm(bent, axis=-1, keepdims=True) < STRAIGHT_M
        out[:, knee] = solve_knee(out[:, hip], out[:, ankle], thigh, shin,
                                  np.where(straight, forward, bent), forward)
    return out


def _rotate(points: np.ndarray, centre: np.ndarray, axis: np.ndarray, angle: float
            ) -> np.ndarray:
    """Rodrigues' rotation of ``points (T, K, 3)`` about ``centre``/``axis`` (T, 3)."""
    v = points - centre[:, None]
    k = axis[:, None]
    cos, sin = np.cos(angle), np.sin(angle)
    return (centre[:, None] + v * cos + np.cross(k, v) * sin
            + k * np.sum(k * v, axis=-1, keepdims=True) * (1 - cos))


def lean_trunk(positions: np.ndarray, angle: float) -> np.ndarray:
    """``positions`` with every joint above the pelvis turned forward by ``angle`` about
    the hip line through the pelvis (the legs as they were)."""
    out = np.array(positions, dtype=np.float64)
    legs = set(_index(*(f'{part}{side}' for side in SIDES for part in LEG)))
    (base,) = _index('SpineBase')
    upper = [j for j in range(out.shape[1]) if j not in legs and j != base]
    left = trunk_axes(positions)[1]
    # turning about +left by a positive angle tips up towards forward (x = left x up)
    out[:, upper] = _rotate(out[:, upper], out[:, base], left, angle)
    return out


def hold_arms(positions: np.ndarray, upper_arm: float, elbow: float, inward: float
              ) -> np.ndarray:
    """``positions`` with both arms in a carrying pose that moves with the trunk: the
    upper arm ``upper_arm`` rad forward of hanging down; the forearm, hand and hand tip in
    one line, ``upper_arm + elbow`` rad up from hanging down in the vertical plane turned
    ``inward`` towards the midline (with ``inward`` 0 the elbow's angle is ``elbow``); the
    thumb pointing up from the wrist. Bone lengths are the clip's own (per frame)."""
    out = np.array(positions, dtype=np.float64)
    forward, left, up = trunk_axes(positions)
    for side, towards_mid in (('Left', -1.0), ('Right', 1.0)):
        chain = _index(*(f'{part}{side}' for part in ARM))
        (thumb,) = _index(f'Thumb{side}')
        lengths = [np.linalg.norm(positions[:, b] - positions[:, a], axis=-1)
                   for a, b in zip(chain[:-1], chain[1:], strict=True)]
        thumb_length = np.linalg.norm(positions[:, thumb] - positions[:, chain[2]], axis=-1)
        upper = -np.cos(upper_arm) * up + np.sin(upper_arm) * forward
        pitch = upper_arm + elbow          # the forearm's angle from hanging down
        ahead = _unit(np.cos(inward) * forward + np.sin(inward) * towards_mid * left)
        fore = _unit(-np.cos(pitch) * up + np.sin(pitch) * ahead)
        directions = [upper] + [fore] * (len(lengths) - 1)
        point = out[:, chain[0]]
        for joint, length, direction in zip(chain[1:], lengths, directions, strict=True):
            point = point + length[:, None] * direction
            out[:, joint] = point
        out[:, thumb] = out[:, chain[2]] + thumb_length[:, None] * _unit(up + 0.5 * fore)
    return out


def hip_to_ankle(positions: np.ndarray) -> float:
    """The clip's median distance from the hips to the ankles (the leg's working length)."""
    hips = _index('HipLeft', 'HipRight')
    ankles = _index('AnkleLeft', 'AnkleRight')
    return float(np.median(np.linalg.norm(positions[:, ankles] - positions[:, hips], axis=-1)))


def restyle(positions: np.ndarray, style: WalkingStyle) -> np.ndarray:
    """``positions (T, 25, 3)`` moved as a person of ``style`` would do the same thing."""
    out = bend_knees(positions, style.knee_drop * hip_to_ankle(positions))
    out = lean_trunk(out, style.lean_rad)
    if style.upper_arm_rad is not None:
        out = hold_arms(out, style.upper_arm_rad, style.elbow_rad, style.inward_rad)
    return out
