"""The tracker noise model and the default model's views of real motion."""

import numpy as np
import pytest
from bag_helpers import CMU_LI

from ngc_ros.data import cmu_li
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.interpolation import span_grid
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.data.ntu_joint_maps import TO_NTU_25
from ngc_ros.data.sensor_noise import frames_that_arrive
from ngc_ros.data.tracker_stream import (
    JointNoise,
    TrackerImperfections,
    add_joint_noise,
    tracker_view,
)
from ngc_ros.data.tracker_views import (
    TrackerConditions,
    condition_clips,
    ntu_positions,
    slow_clip,
    tracker_joints,
)


def test_joint_noise_has_the_stated_spread_and_freezes_joints():
    frames = np.zeros((4000, 25, 3))
    noisy = add_joint_noise(frames, JointNoise(jitter_m=0.01, hold_prob=0.0))
    assert noisy.std() == pytest.approx(0.01, rel=0.02)
    moving = np.arange(200, dtype=float)[:, None, None] * np.ones((1, 25, 3))
    held = add_joint_noise(moving, JointNoise(jitter_m=0.0, hold_prob=0.05, hold_frames=(3, 3)))
    repeated = np.all(np.diff(held, axis=0) == 0.0, axis=-1)     # (199, 25)
    assert 0.05 < repeated.mean() < 0.2        # ~5 % starts x 3 frames, overlaps merge
    assert np.array_equal(add_joint_noise(moving, JointNoise(seed=3)),
                          add_joint_noise(moving, JointNoise(seed=3)))


def test_a_perfect_tracker_view_is_the_motion_on_the_model_grid():
    """Linear motion survives capture and linear resampling exactly."""
    fps, period = 120.0, 0.04
    t = np.arange(361) / fps
    motion = t[:, None, None] * np.array([1.0, -2.0, 0.5]) + np.zeros((1, 4, 3))
    view = tracker_view(motion, fps, period, 30.0, TrackerImperfections(jitter_ms=3.0, seed=1),
                        JointNoise(jitter_m=0.0, hold_prob=0.0))
    start = view[0, 0, 0]                    # the first captured instant
    expected = (start + np.arange(len(view)) * period)[:, None, None] * np.array(
        [1.0, -2.0, 0.5]) + np.zeros((1, 4, 3))
    np.testing.assert_allclose(view, expected, atol=1e-12)
    assert 3.0 - period < start + (len(view) - 1) * period <= 3.0


@pytest.mark.parametrize('frames', [36, 42, 71, 84])
def test_a_view_ending_on_a_grid_step_that_rounds_past_it_keeps_its_last_frame(frames):
    """25 fps motions whose span is a whole number of 40 ms steps, e.g. 1.4 s, where
    ``35 * 0.04`` rounds past 1.4: the last frame is the motion's last, never refused as
    outside the span (a half-speed H3.6M take once stopped a training here)."""
    fps, period = 25.0, 0.04
    motion = (np.arange(frames) / fps)[:, None, None] * np.ones((1, 2, 3))
    view = tracker_view(motion, fps, period, 25.0, TrackerImperfections(),
                        JointNoise(jitter_m=0.0, hold_prob=0.0))
    assert len(view) == frames
    np.testing.assert_allclose(view[-1], motion[-1], atol=1e-12)
    grid = span_grid(0.0, 1.4, period)
    assert len(grid) == 36 and grid[-1] == 1.4 and np.all(np.diff(grid) > 0)


def test_conditions_slow_the_motion_and_hold_real_poses():
    positions = np.cumsum(np.ones((240, 25, 3)) * 0.01, axis=0)
    clip = LabelledClip(positions, np.zeros(240, np.int64), 120.0, 'line')
    slow = slow_clip(clip, 0.5)
    assert slow.fps == 60.0 and slow.positions is clip.positions
    conditions = TrackerConditions(stills_per_clip=3, still_seconds=2.0)
    stills = condition_clips([clip], 'still', 0.04, conditions, still_label=5, seed=0)
    assert len(stills) == 3
    for still in stills:
        assert still.positions.shape == (50, 25, 3) and set(still.labels) == {5}
        pose = np.median(still.positions, axis=0)
        # Held at one of the clip's real poses, up to the tracker noise.
        assert np.min(np.abs(positions - pose).max(axis=(1, 2))) < 0.01
    with pytest.raises(ValueError, match='unknown condition'):
        condition_clips([clip], 'upside-down', 0.04, conditions, 0, 0)


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_real_cmu_walk_is_a_person_walking_at_120_hz():
    frames = cmu_li.read_recording(CMU_LI / 'train' / 'walking' / 'walking_1.txt')
    joints = ntu_positions(frames)
    height = joints[:, 3, 2] - np.minimum(joints[:, 15, 2], joints[:, 19, 2])  # head - feet
    assert 1.3 < np.median(height) < 2.0
    speed = np.linalg.norm(np.diff(joints[:, 0, :2], axis=0), axis=1) * cmu_li.RECORDED_RATE_HZ
    assert 0.5 < np.median(speed) < 2.0       # m/s: a walk only at the true 120 Hz




@pytest.mark.parametrize('layout', ['kinect-v1-20', 'openni-15'])
def test_other_trackers_report_the_joints_their_tables_copy(layout):
    """An NTU-25 body as a Kinect v1 / NiTE tracker reports it: mapped back by the node's
    table, every joint the table copies is the body's own; the rest are synthesised."""
    body = np.random.default_rng(1).normal(size=(4, 25, 3))
    seen = tracker_joints(body, layout)
    assert seen.shape == (4, len(get_layout(layout).joint_names), 3)
    back = remap(seen, joint_mapping(get_layout(layout), get_layout('ntu-25')))
    ntu = get_layout('ntu-25')
    copied = [ntu.index(j) for j, source in TO_NTU_25[layout].items() if isinstance(source, str)]
    np.testing.assert_array_equal(back[:, copied], body[:, copied])
    assert not np.allclose(back, body)          # synthesised joints are not the body's


def test_a_tracker_whose_joints_ntu_lacks_is_refused():
    with pytest.raises(ValueError, match='SPINE_CHEST'):
        tracker_joints(np.zeros((1, 25, 3)), 'k4abt-32')


def test_a_tracker_that_keeps_part_of_its_frames_keeps_them_in_order_with_their_stamps():
    times = np.arange(3000) / 30.0
    frames = times[:, None, None] * np.ones((3000, 2, 3))
    assert frames_that_arrive(times, frames, 1.0, 3)[0] is times        # every frame
    kept_times, kept_frames = frames_that_arrive(times, frames, 0.5, 3)
    assert 0.45 < len(kept_times) / len(times) < 0.55 and kept_times[0] == 0.0
    assert np.all(np.diff(kept_times) > 0)
    np.testing.assert_array_equal(kept_frames[:, 0, 0], kept_times)     # still paired
    again, _ = frames_that_arrive(times, frames, 0.5, 3)
    np.testing.assert_array_equal(again, kept_times)                     # drawn from the seed
    only_first, _ = frames_that_arrive(times, frames, 0.0, 3)
    assert only_first.tolist() == [0.0]
