"""Label filter variants replayed on stored ticks: the replay is the core's own labels, and
the measures the label studies decide on count what they say, on streams built here."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.motion_segments import equal_runs
from ngc_ros.data.real_sensors import SensorRecording
from ngc_ros.evaluation.label_replay import (
    Stream,
    recording_walks,
    replayed,
    streamed,
    tally,
    tracked,
    unfounded,
    variant_core,
)
from ngc_ros.evaluation.stream_scoring import stream_predictions
from ngc_ros.model.runner import ModelRunner


def gliding(seconds: float = 4.0, speed: float = 0.8) -> tuple[np.ndarray, np.ndarray]:
    """(stamps s, NTU-25 frames z up) of a body carried along x at ``speed``, 30 Hz, its
    limbs (not the root) swinging so that the random network's labels change."""
    stamps = np.arange(int(seconds * 30)) / 30.0
    pose = np.zeros((25, 3))
    pose[:, 2] = np.linspace(0.0, 1.7, 25)
    pose[:, 1] = np.linspace(-0.3, 0.3, 25)
    frames = pose[None] + stamps[:, None, None] * np.array([speed, 0.0, 0.0])
    phase, limbs = np.arange(25) * 0.7, np.arange(25) > 4
    frames[:, :, 2] += 0.3 * np.sin(3 * stamps[:, None] + phase) * limbs
    frames[:, :, 1] += 0.3 * np.cos(2 * stamps[:, None] + phase) * limbs
    return stamps, frames


@pytest.mark.parametrize('settings', [{}, {'label_dwell_s': 0.1},
                                      {'label_dwell_s': 0.1, 'label_travel_speed': 0.5}])
def test_a_replayed_variant_publishes_what_a_core_of_its_settings_publishes(
        decisive_taxonomy_model, settings):
    runner = ModelRunner.from_checkpoint(decisive_taxonomy_model)
    stamps, frames = gliding()
    stream = streamed(runner, 'glide', stamps, frames)
    core = PredictorCore(runner, dataclasses.replace(CoreConfig(input_layout='ntu-25'),
                                                     **settings))
    direct = tuple(p.label for p in stream_predictions(core, stamps, frames))
    assert replayed(variant_core(runner, settings), stream) == direct
    assert np.allclose(stream.travel_mps, 0.8)          # the body's speed over the floor
    if not settings:
        assert direct == stream.published


def test_the_replay_feeds_each_ticks_scores_and_travel_to_the_variants_filter(taxonomy_model):
    """Ticks built here, far from any tie: standing, then walking, the body travelling
    1 m/s throughout; with the travel witness walking is published within a few ticks,
    without it after the 1-s dwell."""
    runner = ModelRunner.from_checkpoint(taxonomy_model)
    stand, walk = (np.full(len(taxonomy.CLASSES), 1e-4) for _ in range(2))
    stand[taxonomy.class_index('standing')] = walk[taxonomy.class_index('walking')] = 1.0
    stamps = np.arange(60) / 30.0
    stream = Stream('hand', stamps, [stand] * 20 + [walk] * 40, np.ones(60), (), None)
    later = replayed(variant_core(runner, {}), stream)
    sooner = replayed(variant_core(runner, {'label_travel_speed': 0.5}), stream)
    assert later[:20] == sooner[:20] == ('standing',) * 20
    assert 20 <= sooner.index(taxonomy.WALKING) <= 23
    assert stamps[later.index(taxonomy.WALKING)] - stamps[20] >= 1.0
    slow = Stream('hand', stamps, stream.scores, np.full(60, 0.4), (), None)
    assert replayed(variant_core(runner, {'label_travel_speed': 0.5}), slow) == later


def hand_stream(truth: str, published: str) -> Stream:
    """A stream of one tick per character (0.5 s apart): s standing, w walking, i sitting."""
    names = {'s': 'standing', 'w': taxonomy.WALKING, 'i': 'sitting'}
    return Stream('hand', np.arange(len(truth)) * 0.5, [np.ones(3)] * len(truth),
                  np.zeros(len(truth)), tuple(names[c] for c in published),
                  tuple(names[c] for c in truth))


def test_a_change_is_unfounded_where_the_truth_never_has_the_new_label_near_it():
    stream = hand_stream('sssswwwwsssssss', 'ssssssswwwsiiss')
    # walking at 3.5 s: the truth walks from 2 s (founded); standing at 5 s: founded;
    # sitting at 5.5 s: never in the truth (unfounded); standing again at 6.5 s: founded
    assert equal_runs(stream.published) == [(0, 7), (7, 10), (10, 11), (11, 13), (13, 15)]
    assert unfounded(stream.published, stream) == 1


def test_a_tally_counts_shares_of_the_truths_ticks_and_the_delays():
    stream = hand_stream('sssssswwwwwwsssss', 'ssssssssswwwwwwss')
    row = tally('hand', [stream], [stream.published], [('a', 'b', 'b'), ('a',)])
    assert row.walking_share == pytest.approx(3 / 6)             # 3 of the 6 walking ticks
    assert row.false_walking == pytest.approx(3 / 11)            # 3 of the 11 others
    assert row.agreement == pytest.approx(11 / 17)
    assert (row.changes, row.unfounded, row.real_changes) == (2, 0, [1, 0])
    # the walk starts at 3 s and is followed at 4.5 s; it stops at 6 s, followed at 7.5 s
    assert row.start_delays_s == pytest.approx([1.5]) and row.stop_delays_s == pytest.approx(
        [1.5])


def test_a_tracker_reports_its_joints_and_keeps_its_share_of_frames(taxonomy_model):
    runner = ModelRunner.from_checkpoint(taxonomy_model)
    stamps, frames = gliding(8.0)
    labels = np.full(len(stamps), taxonomy.class_index('walking'))
    clip = LabelledClip(frames, labels, 30.0, 'glide')
    whole, = tracked(runner, [clip], 5)
    half, = tracked(runner, [clip], 5, layout='kinect-v1-20', kept=0.5)
    assert 0.4 < len(half.stamps_s) / len(whole.stamps_s) < 0.6
    assert set(half.truth) == {taxonomy.WALKING}
    assert np.allclose(np.nanmedian(half.travel_mps), 0.8, atol=0.05)


@pytest.mark.parametrize('up_axis', ['y', '-y'])
def test_a_recordings_walks_are_where_its_pelvis_travels_over_the_floor(up_axis):
    """3 s still, 3 s walking 1 m/s along the camera's depth axis z, 3 s still; the body
    bobbing up and down (y) all along, which is no travel."""
    stamps = np.arange(270) / 30.0
    depth = np.clip(stamps - 3.0, 0.0, 3.0)
    positions = np.zeros((270, 25, 3))
    positions[:, :, 2] = 2.0 + depth[:, None]
    positions[:, :, 1] = 0.2 * np.sin(4 * stamps)[:, None] * (1 if up_axis == 'y' else -1)
    recording = SensorRecording('test/walk', stamps, positions, np.full((270, 25), 2), 'ntu-25',
                                up_axis, (2,))
    (start, end), = recording_walks(recording)
    assert start == pytest.approx(3.0, abs=0.6) and end == pytest.approx(6.0, abs=0.6)
