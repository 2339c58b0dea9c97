"""The tracker measures on synthetic recordings whose answers are known by construction."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.real_sensors import SensorRecording
from ngc_ros.data.tracker_stream import JointNoise, TrackerImperfections
from ngc_ros.evaluation.simulated_tracker import SimulatedTracker, simulated_view
from ngc_ros.evaluation.tracker_measures import (
    JOINT_GROUPS,
    frame_timing,
    group_indices,
    tracker_profile,
    white_difference_ratio,
)

NTU = get_layout('ntu-25').joint_names
RATE_HZ = 30.0
FRAMES = 3000


def _pose():
    """A standing ntu-25 pose, z up: joint j at (0.01 j, 0.02 j, 0.05 j) off a base."""
    joints = np.arange(25)[:, None]
    return np.array([0.3, -0.1, 1.0]) + joints * np.array([0.01, 0.02, 0.05])


def _recording(positions, confidence=None, stamps=None, up_axis='z'):
    frames = len(positions)
    return SensorRecording('synthetic', np.arange(frames) / RATE_HZ if stamps is None
                           else stamps, positions,
                           np.full(positions.shape[:2], 2) if confidence is None
                           else confidence, 'ntu-25', up_axis, (2,))


def _ar1(rng, shape, rho):
    """AR(1) noise of unit marginal variance along axis 0."""
    white = rng.normal(size=shape)
    out = np.empty(shape)
    out[0] = white[0]
    for t in range(1, shape[0]):
        out[t] = rho * out[t - 1] + np.sqrt(1 - rho ** 2) * white[t]
    return out


@pytest.mark.parametrize('layout', sorted(JOINT_GROUPS))
def test_groups_cover_every_joint_once(layout):
    indices = np.concatenate(list(group_indices(layout).values()))
    assert sorted(indices) == list(range(len(get_layout(layout).joint_names)))


def test_white_noise_reads_its_sd_and_ratio_three():
    sd = 0.004
    noise = np.random.default_rng(1).normal(0.0, sd, (FRAMES, 25, 3))
    profile = tracker_profile([_recording(_pose() + noise)])
    for group in JOINT_GROUPS['ntu-25']:
        assert profile.jitter_m[group] == pytest.approx(sd, rel=0.04), group
        assert profile.difference_ratio[group] == pytest.approx(3.0, abs=0.1), group
    assert profile.still_fraction > 0.98  # 4 mm of noise is not motion


@pytest.mark.parametrize('rho', [0.3, 0.5])
def test_ar1_noise_has_the_ratio_three_minus_rho(rho):
    noise = 0.003 * _ar1(np.random.default_rng(2), (FRAMES, 25, 3), rho)
    profile = tracker_profile([_recording(_pose() + noise)])
    for group in ('trunk', 'legs'):
        assert profile.difference_ratio[group] == pytest.approx(3 - rho, abs=0.08), group


def test_white_difference_ratio_is_three_without_a_fit_in_the_limit():
    assert white_difference_ratio(301, 0) == pytest.approx(3.0, abs=0.02)
    assert white_difference_ratio(15, 2) > 3.0  # detrending removes low frequencies


def test_slow_drift_is_fitted_away_and_fast_motion_left_out():
    rng = np.random.default_rng(3)
    positions = _pose() + rng.normal(0.0, 0.002, (FRAMES, 25, 3))
    t = np.arange(FRAMES) / RATE_HZ
    positions[:, :, 0] += 0.01 * t[:, None]  # every joint drifts 1 cm/s: still
    hand = NTU.index('HandLeft')
    positions[:, hand, 1] += 0.3 * np.sin(2 * np.pi * t)  # a hand waving 0.3 m at 1 Hz
    profile = tracker_profile([_recording(positions)])
    assert profile.jitter_m['trunk'] == pytest.approx(0.002, rel=0.05)
    assert profile.jitter_m['hands'] == pytest.approx(0.002, rel=0.1)  # the other hand
    waving = tracker_profile([_recording(positions[:, [hand] * 25])])
    assert np.isnan(waving.jitter_m['trunk']) and waving.still_fraction < 0.1


def test_lost_frames_are_counted_and_kept_out_of_the_clock_jitter():
    nominal = np.arange(400) / RATE_HZ
    kept = np.ones(400, dtype=bool)
    kept[[10, 50, 51, 52, 300]] = False  # one, three, one frames lost
    timing = frame_timing([nominal[kept]])
    assert timing.lost_frames == 5 and timing.expected_frames == 400
    assert timing.lost_fraction == pytest.approx(5 / 400)
    assert timing.period_s == pytest.approx(1 / RATE_HZ)
    assert timing.clock_sd_s == pytest.approx(0.0, abs=1e-12)
    assert timing.interval_sd_s > 0.005


def test_windows_across_a_lost_frame_are_not_counted():
    rng = np.random.default_rng(4)
    positions = _pose() + rng.normal(0.0, 0.001, (60, 25, 3))
    positions[30:] += [0.0, 0.0, 0.015]  # the person stepped while frames were lost
    stamps = np.arange(60) / RATE_HZ
    stamps[30:] += 0.2
    profile = tracker_profile([_recording(positions, stamps=stamps)],
                              [np.ones((60, 25), dtype=bool)])
    assert profile.jitter_m['trunk'] == pytest.approx(0.001, rel=0.2)
    assert profile.timing.lost_frames == 6


def test_inferred_offsets_against_tracked_neighbours():
    positions = np.repeat(_pose()[None], 100, axis=0)
    confidence = np.full((100, 25), 2)
    wrist = NTU.index('WristRight')
    positions[20:25, wrist] += [0.03, 0.0, 0.04]  # 5 cm off for five frames
    confidence[20:25, wrist] = 1
    profile = tracker_profile([_recording(positions, confidence)])
    assert profile.inferred_offset_m == pytest.approx(0.05)
    assert profile.tracked_offset_m == pytest.approx(0.0, abs=1e-12)
    assert profile.inferred_fraction == pytest.approx(5 / 2500)


def test_bone_length_variation():
    positions = np.repeat(_pose()[None], 100, axis=0)
    tip, hand = NTU.index('HandTipLeft'), NTU.index('HandLeft')
    bone = _pose()[tip] - _pose()[hand]
    positions[:, tip] = _pose()[hand] + bone * (1 + 0.1 * np.tile([1, -1], 50))[:, None]
    cv = tracker_profile([_recording(positions)]).bone_cv
    assert cv['HandTipLeft-HandLeft'] == pytest.approx((0.1,))
    assert cv['ElbowLeft-ShoulderLeft'] == pytest.approx((0.0,), abs=1e-12)


@pytest.mark.parametrize('up_axis', ['z', '-y'])
def test_trunk_points_along_the_trunk(up_axis):
    up = np.array([0.0, 0.0, 1.0]) if up_axis == 'z' else np.array([0.0, -1.0, 0.0])
    side = np.array([1.0, 0.0, 0.0])
    pose = np.zeros((25, 3))
    for name, position in {'HipLeft': -0.1 * side, 'HipRight': 0.1 * side,
                           'SpineBase': -0.006 * up, 'ShoulderLeft': -0.2 * side + 0.5 * up,
                           'ShoulderRight': 0.2 * side + 0.5 * up,
                           'SpineShoulder': 0.53 * up + 0.01 * side}.items():
        pose[NTU.index(name)] = position
    profile = tracker_profile([_recording(np.repeat(pose[None], 20, axis=0),
                                          up_axis=up_axis)])
    assert profile.spine_base_m == pytest.approx(-0.006)
    assert profile.spine_shoulder_m == pytest.approx(0.03)


def test_simulated_view_marks_the_inferred_joints_it_moved():
    tracker = SimulatedTracker(30.0, TrackerImperfections(seed=5),
                               JointNoise(jitter_m=0.0, hold_prob=0.0, inferred_prob=0.01,
                                          seed=5))
    view = simulated_view(_pose(), tracker, 'test')
    moved = np.any(np.abs(view.positions - _pose()) > 1e-9, axis=-1)
    assert moved.any()
    np.testing.assert_array_equal(view.confidence == 1, moved)
    assert view.stamps_s[0] == 0.0 and len(view.stamps_s) == 301


def test_simulated_white_tracker_reads_its_noise():
    tracker = SimulatedTracker(30.0, TrackerImperfections(jitter_ms=2.0, drop_prob=0.02,
                                                          seed=6),
                               JointNoise(jitter_m=0.01, hold_prob=0.0, seed=6))
    view = simulated_view(_pose(), tracker, 'white')
    profile = tracker_profile([view], [np.ones(view.positions.shape[:2], dtype=bool)])
    assert profile.jitter_m['trunk'] == pytest.approx(0.01, rel=0.1)
    assert profile.difference_ratio['trunk'] == pytest.approx(3.0, abs=0.25)
    assert 0.002 < profile.timing.clock_sd_s < 0.004  # 2 ms on each stamp: sqrt(2) x 2 ms
