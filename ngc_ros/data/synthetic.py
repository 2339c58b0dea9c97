"""Deterministic synthetic labelled human motion on the ``ntu-25`` layout.

A sequence is a chain of action segments ('walk', 'wave', 'squat', 'reach',
'idle'). Each action is a set of joint-angle trajectories (rotation vectors
of a joint's children, about the body axes x forward, y left, z up) with a
random speed, amplitude and phase per segment; 'wave' and 'reach' use the
right or left arm at random. Neighbouring segments are cross-faded over
:data:`BLEND_S` seconds so the motion stays smooth while the per-frame label
switches exactly at the segment boundary. Forward kinematics on the rest
skeleton, scaled per sequence, gives positions in metres, z up; each frame is
then lowered or raised so that its lowest joint touches the floor (z = 0),
and the whole sequence is turned to a random heading and start position.

Bone lengths are constant over time (the angles only rotate bones) and the
same seed always gives the same sequence.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.kinematics import axis_rotation, forward_kinematics
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.rotations import expmap_to_rotmat

#: The action classes, in label-index order.
SYNTHETIC_CLASSES: tuple[str, ...] = ('walk', 'wave', 'squat', 'reach', 'idle')
#: Cross-fade between consecutive segments, seconds.
BLEND_S = 0.4
_SEGMENT_S = (2.0, 4.0)
_BODY_SCALE = (0.9, 1.1)
_SPEED = (0.8, 1.25)
_AMPLITUDE = (0.75, 1.2)

_LAYOUT = get_layout('ntu-25')
_JOINT = {name: i for i, name in enumerate(_LAYOUT.joint_names)}

# Rest offsets (metres) of a ~1.70 m person facing +x, left +y, up +z, arms
# hanging; right-side joints mirror the left ones (y negated).
_LEFT_OFFSETS = {
    'ShoulderLeft': (-0.01, 0.17, -0.04), 'ElbowLeft': (0.0, 0.0, -0.28),
    'WristLeft': (0.0, 0.0, -0.25), 'HandLeft': (0.0, 0.0, -0.08),
    'HandTipLeft': (0.0, 0.0, -0.07), 'ThumbLeft': (0.04, 0.0, -0.06),
    'HipLeft': (0.0, 0.09, -0.06), 'KneeLeft': (0.0, 0.0, -0.42),
    'AnkleLeft': (0.0, 0.0, -0.40), 'FootLeft': (0.12, 0.0, -0.06),
}
_CENTRE_OFFSETS = {
    'SpineBase': (0.0, 0.0, 0.0), 'SpineMid': (0.0, 0.0, 0.26),
    'SpineShoulder': (0.0, 0.0, 0.24), 'Neck': (0.0, 0.0, 0.08), 'Head': (0.02, 0.0, 0.13),
}
_REST_OFFSETS = np.array([
    _CENTRE_OFFSETS.get(name) or _LEFT_OFFSETS.get(name)
    or np.multiply(_LEFT_OFFSETS[name.replace('Right', 'Left')], (1, -1, 1))
    for name in _LAYOUT.joint_names], dtype=np.float64)
#: Pelvis height of the rest skeleton (before per-frame floor contact).
_PELVIS_HEIGHT = 0.94

# Joint index of each joint's mirror image (Left <-> Right), and how a rotation
# vector changes under the mirror y -> -y (it is a pseudovector).
_MIRROR = np.array([_JOINT[n.replace('Left', '#').replace('Right', 'Left').replace('#', 'Right')]
                    for n in _LAYOUT.joint_names])
_MIRROR_SIGNS = np.array([-1.0, 1.0, -1.0])


class SyntheticError(ValueError):
    """An unknown action or layout, or a bad duration or count."""


@dataclass(frozen=True)
class SyntheticSequence:
    """Positions ``(T, N, 3)`` metres z up, ``labels (T,)`` indices into ``class_names``."""

    positions: np.ndarray
    labels: np.ndarray
    class_names: tuple[str, ...]
    fps: float
    layout: str


@dataclass(frozen=True)
class _Style:
    """Per-segment randomness: speed and amplitude factors, phase (radians), mirrored side."""

    speed: float
    amplitude: float
    phase: float
    left_side: bool


class _Track:
    """Rotation vectors ``(T, N, 3)`` and forward speed ``(T,)`` an action writes into."""

    def __init__(self, frames: int) -> None:
        self.rotvecs = np.zeros((frames, _LAYOUT.num_joints, 3))
        self.speed = np.zeros(frames)

    def turn(self, joint: str, axis: str, angle: np.ndarray | float) -> None:
        """Add ``angle`` (radians) about body ``axis`` to the rotation of ``joint``'s children."""
        self.rotvecs[:, _JOINT[joint], 'xyz'.index(axis)] += angle


def _phase(t: np.ndarray, hertz: float, style: _Style) -> np.ndarray:
    """Cycle phase (radians) at times ``t`` for an action of base rate ``hertz``."""
    return 2 * np.pi * hertz * style.speed * t + style.phase


def _walk(track: _Track, t: np.ndarray, style: _Style) -> None:
    """Antiphase leg swing with knee flexion during swing, counter-swinging arms."""
    phase, a = _phase(t, 0.9, style), style.amplitude
    swing = 0.45 * a * np.sin(phase)  # left hip flexion (thigh forward is -y)
    track.turn('HipLeft', 'y', -swing)
    track.turn('HipRight', 'y', swing)
    track.turn('KneeLeft', 'y', 0.6 * a * np.maximum(0.0, np.cos(phase)))
    track.turn('KneeRight', 'y', 0.6 * a * np.maximum(0.0, -np.cos(phase)))
    track.turn('ShoulderLeft', 'y', 0.7 * swing)
    track.turn('ShoulderRight', 'y', -0.7 * swing)
    track.turn('SpineMid', 'z', 0.1 * swing)
    track.speed += 1.3 * a * style.speed


def _wave(track: _Track, t: np.ndarray, style: _Style) -> None:
    """Right arm raised to the side, forearm swinging in the body's plane."""
    phase = _phase(t, 1.5, style)
    track.turn('ShoulderRight', 'x', -2.4)
    track.turn('ElbowRight', 'x', -0.3 + 0.5 * style.amplitude * np.sin(phase))


def _squat(track: _Track, t: np.ndarray, style: _Style) -> None:
    """Repeated squats: hips and knees flex, ankles keep the feet flat, arms go forward."""
    depth = style.amplitude * (1 - np.cos(_phase(t, 0.4, style))) / 2
    for side in ('Left', 'Right'):
        track.turn('Hip' + side, 'y', -1.3 * depth)
        track.turn('Knee' + side, 'y', 2.0 * depth)
        track.turn('Ankle' + side, 'y', -0.7 * depth)
        track.turn('Shoulder' + side, 'y', -1.0 * depth)
    track.turn('SpineMid', 'y', 0.5 * depth)


def _reach(track: _Track, t: np.ndarray, style: _Style) -> None:
    """Right arm repeatedly lifted forward to shoulder height with a slight lean."""
    extent = style.amplitude * (1 - np.cos(_phase(t, 0.5, style))) / 2
    track.turn('ShoulderRight', 'y', -1.5 * extent)
    track.turn('ElbowRight', 'y', -0.2)
    track.turn('SpineMid', 'y', 0.25 * extent)


def _idle(track: _Track, t: np.ndarray, style: _Style) -> None:
    """Standing with a slow sway of the upper body."""
    phase, a = _phase(t, 0.25, style), style.amplitude
    track.turn('SpineMid', 'x', 0.03 * a * np.sin(phase))
    track.turn('SpineMid', 'y', 0.02 * a * np.sin(2 * phase))


_ACTIONS: dict[str, Callable[[_Track, np.ndarray, _Style], None]] = {
    'walk': _walk, 'wave': _wave, 'squat': _squat, 'reach': _reach, 'idle': _idle}
_ONE_ARMED = ('wave', 'reach')


def _base_pose(track: _Track) -> None:
    """Arms slightly away from the body and elbows slightly bent, under every action."""
    track.turn('ShoulderLeft', 'x', 0.1)
    track.turn('ShoulderRight', 'x', -0.1)
    track.turn('ElbowLeft', 'y', -0.15)
    track.turn('ElbowRight', 'y', -0.15)


def _segment_weights(segment_of_frame: np.ndarray, segments: int, fps: float) -> np.ndarray:
    """``(T, segments)`` cross-fade weights: the one-hot segment path box-filtered over BLEND_S."""
    one_hot = np.eye(segments)[segment_of_frame]
    width = max(1, int(round(BLEND_S * fps)))
    padded = np.pad(one_hot, ((width // 2, width - 1 - width // 2), (0, 0)), mode='edge')
    cumulative = np.cumsum(np.pad(padded, ((1, 0), (0, 0))), axis=0)
    return (cumulative[width:] - cumulative[:-width]) / width


def _random_actions(rng: np.random.Generator, count: int) -> list[tuple[str, float]]:
    """``count`` (action, seconds) pairs, no action twice in a row."""
    actions: list[tuple[str, float]] = []
    for _ in range(count):
        choices = [a for a in SYNTHETIC_CLASSES if not actions or a != actions[-1][0]]
        actions.append((str(rng.choice(choices)), float(rng.uniform(*_SEGMENT_S))))
    return actions


def _generate(rng: np.random.Generator, actions: Sequence[tuple[str, float]] | None,
              num_actions: int, fps: float, layout: str) -> SyntheticSequence:
    if layout != _LAYOUT.name:
        raise SyntheticError(f'synthetic motion exists for layout {_LAYOUT.name!r} only, '
                             f'not {layout!r}')
    if not fps > 0 or num_actions < 1:
        raise SyntheticError(f'need fps > 0 and num_actions >= 1, got {fps} and {num_actions}')
    actions = list(actions) if actions is not None else _random_actions(rng, num_actions)
    lengths = [int(round(seconds * fps)) for _, seconds in actions]
    unknown = [a for a, _ in actions if a not in _ACTIONS]
    if unknown or not actions or min(lengths) < 1:
        raise SyntheticError(f'actions must be a non-empty list of ({"|".join(_ACTIONS)}, '
                             f'seconds >= one frame); got {actions}')
    segment_of_frame = np.repeat(np.arange(len(actions)), lengths)
    t = np.arange(len(segment_of_frame)) / fps
    weights = _segment_weights(segment_of_frame, len(actions), fps)
    blended = _Track(len(t))
    for segment, (action, _) in enumerate(actions):
        style = _Style(rng.uniform(*_SPEED), rng.uniform(*_AMPLITUDE),
                       rng.uniform(0, 2 * np.pi), action in _ONE_ARMED and rng.random() < 0.5)
        track = _Track(len(t))
        _ACTIONS[action](track, t, style)
        if style.left_side:
            track.rotvecs = track.rotvecs[:, _MIRROR] * _MIRROR_SIGNS
        blended.rotvecs += weights[:, segment, None, None] * track.rotvecs
        blended.speed += weights[:, segment] * track.speed
    _base_pose(blended)
    scale = rng.uniform(*_BODY_SCALE)
    translations = np.broadcast_to(_REST_OFFSETS * scale, blended.rotvecs.shape).copy()
    translations[:, _LAYOUT.root] = np.stack(
        [np.cumsum(blended.speed) / fps, np.zeros(len(t)), np.full(len(t), _PELVIS_HEIGHT)], 1)
    positions = forward_kinematics(_LAYOUT.parents, translations,
                                   expmap_to_rotmat(blended.rotvecs))
    heading = axis_rotation('Z', rng.uniform(-np.pi, np.pi))
    start = np.append(rng.uniform(-1.0, 1.0, size=2), 0.0)
    positions = positions @ heading.T + start
    positions[..., 2] -= positions[..., 2].min(axis=1, keepdims=True)
    labels = np.array([SYNTHETIC_CLASSES.index(a) for a, _ in actions])[segment_of_frame]
    return SyntheticSequence(positions, labels, SYNTHETIC_CLASSES, float(fps), layout)


def generate_sequence(seed: int, actions: Sequence[tuple[str, float]] | None = None, *,
                      num_actions: int = 3, fps: float = 25.0,
                      layout: str = 'ntu-25') -> SyntheticSequence:
    """One sequence from ``seed``: the given (action, seconds) segments, or ``num_actions``
    random ones of 2-4 s each (no action twice in a row)."""
    return _generate(np.random.default_rng(seed), actions, num_actions, fps, layout)


def generate_dataset(seed: int, count: int, *, num_actions: int = 3, fps: float = 25.0,
                     layout: str = 'ntu-25') -> list[SyntheticSequence]:
    """``count`` random sequences; sequence *i* depends only on ``(seed, i)``."""
    if count < 0:
        raise SyntheticError(f'count must be >= 0, got {count}')
    return [_generate(np.random.default_rng([seed, i]), None, num_actions, fps, layout)
            for i in range(count)]
