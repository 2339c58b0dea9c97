"""Walking styles by geometry: every bone keeps its length, the feet stay, the pose moves
as asked (the knee's inverse kinematics against a hand-solved case, the lean and the elbow's
angle against their parameters)."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.synthetic import generate_sequence
from ngc_ros.data.walking_styles import (
    WalkingStyle,
    bend_knees,
    hip_to_ankle,
    hold_arms,
    lean_trunk,
    restyle,
    solve_knee,
    trunk_axes,
)

LAYOUT = get_layout('ntu-25')
J = LAYOUT.index


@pytest.fixture(scope='module')
def walk() -> np.ndarray:
    """A synthetic NTU-25 walker, metres, z up."""
    return generate_sequence(3, [('walk', 2.0)]).positions


def bone_lengths(positions: np.ndarray) -> np.ndarray:
    """(T, edges) the length of every bone of the layout."""
    edges = np.array(LAYOUT.edges())
    return np.linalg.norm(positions[:, edges[:, 0]] - positions[:, edges[:, 1]], axis=-1)


def angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between vectors (..., 3), radians."""
    cos = np.sum(a * b, -1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    return np.arccos(np.clip(cos, -1.0, 1.0))


def test_solve_knee_matches_a_hand_solved_leg():
    # hip 1 m up, ankle 0.2 m up below it, thigh = shin = 0.5: the knee is 0.4 below the
    # hip along the line and sqrt(0.25 - 0.16) = 0.3 to the side the bend points to
    hip, ankle = np.array([[0.0, 0.0, 1.0]]), np.array([[0.0, 0.0, 0.2]])
    knee = solve_knee(hip, ankle, np.array([0.5]), np.array([0.5]),
                      np.array([[1.0, 0.0, -0.3]]), np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_allclose(knee, [[0.3, 0.0, 0.6]], atol=1e-12)
    # no bend to follow: the fallback's side; out of reach: a straight leg
    flat = solve_knee(hip, ankle, np.array([0.5]), np.array([0.5]),
                      np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_allclose(flat, [[0.0, 0.3, 0.6]], atol=1e-12)
    far = solve_knee(hip, np.array([[0.0, 0.0, -0.5]]), np.array([0.5]), np.array([0.5]),
                     np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    np.testing.assert_allclose(far, [[0.0, 0.0, 0.5]], atol=1e-6)


def test_bent_knees_lower_the_body_and_keep_the_feet_and_the_bones(walk):
    drop = 0.1
    bent = bend_knees(walk, drop)
    feet = [J(f'{part}{side}') for side in ('Left', 'Right') for part in ('Ankle', 'Foot')]
    np.testing.assert_allclose(bent[:, feet], walk[:, feet])
    for joint in ('SpineBase', 'Head', 'HandLeft', 'HipRight'):
        np.testing.assert_allclose(bent[:, J(joint)] - walk[:, J(joint)],
                                   [[0, 0, -drop]] * len(walk), atol=1e-12)
    np.testing.assert_allclose(bone_lengths(bent), bone_lengths(walk), atol=1e-9)
    # the knees bend further, on the side of the hip-ankle line they bent to (forward
    # where the leg was straight)
    for side in ('Left', 'Right'):
        hip, knee, ankle = J(f'Hip{side}'), J(f'Knee{side}'), J(f'Ankle{side}')
        before = angle(walk[:, hip] - walk[:, knee], walk[:, ankle] - walk[:, knee])
        after = angle(bent[:, hip] - bent[:, knee], bent[:, ankle] - bent[:, knee])
        assert np.all(after < before)
        forward = trunk_axes(walk)[0]
        side_now = np.sum((bent[:, knee] - 0.5 * (bent[:, hip] + bent[:, ankle])) * forward, -1)
        side_then = np.sum((walk[:, knee] - 0.5 * (walk[:, hip] + walk[:, ankle])) * forward, -1)
        clear = np.abs(side_then) > 0.01      # a clearly bent recorded knee
        assert clear.sum() > 10
        assert np.all(np.sign(side_now[clear]) == np.sign(side_then[clear]))
        assert np.all(side_now[np.abs(side_then) < 0.005] > 0)


def test_the_lean_turns_the_trunk_forward_by_its_angle(walk):
    lean = np.radians(20.0)
    leant = lean_trunk(walk, lean)
    legs = [J(f'{part}{side}') for side in ('Left', 'Right')
            for part in ('Hip', 'Knee', 'Ankle', 'Foot')] + [J('SpineBase')]
    np.testing.assert_allclose(leant[:, legs], walk[:, legs])
    np.testing.assert_allclose(bone_lengths(leant), bone_lengths(walk), atol=1e-9)
    base, top = J('SpineBase'), J('SpineShoulder')
    np.testing.assert_allclose(angle(leant[:, top] - leant[:, base], walk[:, top] - walk[:, base]),
                               lean, atol=1e-9)
    forward = trunk_axes(walk)[0]
    assert np.all(np.sum((leant[:, top] - walk[:, top]) * forward, -1) > 0)


def test_held_arms_have_their_elbow_angle_and_the_hands_in_front(walk):
    straight_ahead = hold_arms(walk, np.radians(20.0), np.radians(90.0), 0.0)
    held = hold_arms(walk, np.radians(20.0), np.radians(90.0), np.radians(30.0))
    np.testing.assert_allclose(bone_lengths(held), bone_lengths(walk), atol=1e-9)
    forward = trunk_axes(walk)[0]
    for side in ('Left', 'Right'):
        shoulder, elbow, wrist = J(f'Shoulder{side}'), J(f'Elbow{side}'), J(f'Wrist{side}')
        bend = np.pi - angle(straight_ahead[:, shoulder] - straight_ahead[:, elbow],
                             straight_ahead[:, wrist] - straight_ahead[:, elbow])
        np.testing.assert_allclose(bend, np.radians(90.0), atol=1e-9)
        ahead = np.sum((held[:, J(f'Hand{side}')] - held[:, J('SpineBase')]) * forward, -1)
        assert np.all(ahead > 0.15)
    # the arms no longer swing: hands fixed relative to the trunk
    hands = held[:, [J('HandLeft'), J('HandRight')]] - held[:, [J('SpineShoulder')]]
    recorded = walk[:, [J('HandLeft'), J('HandRight')]] - walk[:, [J('SpineShoulder')]]
    assert hands.std(axis=0).max() < 0.5 * recorded.std(axis=0).max()
    # turned inward, the hands come closer together than straight ahead
    def gap(pose):
        return np.linalg.norm(pose[:, J('HandLeft')] - pose[:, J('HandRight')], axis=-1)
    assert np.all(gap(held) < gap(straight_ahead) - 0.05)


def test_a_neutral_style_changes_nothing_and_the_drop_is_a_share_of_the_leg(walk):
    np.testing.assert_allclose(restyle(walk, WalkingStyle(0.0, 0.0)), walk, atol=1e-9)
    drop = 0.1 * hip_to_ankle(walk)
    np.testing.assert_allclose(restyle(walk, WalkingStyle(0.1, 0.0)), bend_knees(walk, drop))
