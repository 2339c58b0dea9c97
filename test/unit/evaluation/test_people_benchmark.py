"""Streams scored against their own later frames, and the people benchmark end to end.

The stream scorer is checked on motion whose answers are known (a body gliding at
constant speed: constant velocity is exact, zero velocity is off by speed x time); the
benchmark and its ``evaluate`` command on a tiny S5 tree and a Kinect v2 file written in
the published layouts, with a small random model of the taxonomy's classes.
"""
from __future__ import annotations

import json
import lzma

import numpy as np
import pytest
from sensor_files import write_kinect_v2_csv

from ngc_ros.cli import evaluate
from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.layouts import get_layout
from ngc_ros.evaluation.people_benchmark import PeopleResults, slowed
from ngc_ros.evaluation.stream_scoring import StreamScore, score_stream, targets_at
from ngc_ros.model.runner import ModelRunner

NTU = get_layout('ntu-25')


def standing_pose() -> np.ndarray:
    """A plausible NTU-25 body (z up, metres): joints spread over 1.7 m."""
    rng = np.random.default_rng(3)
    pose = rng.normal(0.0, 0.15, (25, 3))
    pose[:, 2] = np.linspace(0.0, 1.7, 25)
    return pose


def test_targets_are_interpolated_and_gaps_are_not_scored():
    stamps = np.array([0.0, 0.1, 0.2, 0.5])
    frames = stamps[:, None, None] * np.ones((4, 2, 3))
    values, ok = targets_at(stamps, frames, np.array([0.05, 0.2, 0.3, 0.6, -0.1]))
    np.testing.assert_allclose(values[:2, 0, 0], [0.05, 0.2])
    assert ok.tolist() == [True, True, False, False, False]   # 0.2 -> 0.5 is a gap


def test_gliding_at_constant_speed_constant_velocity_is_exact(taxonomy_model):
    runner = ModelRunner.from_checkpoint(taxonomy_model)
    stamps = np.arange(90) / 30.0
    speed = np.array([0.5, 0.0, 0.0])                   # 0.5 m/s along x
    frames = standing_pose()[None] + stamps[:, None, None] * speed
    score = score_stream('glide', runner, stamps, frames, 'ntu-25')
    horizon_s = (np.arange(1, 11)) * 0.04
    np.testing.assert_allclose(score.errors['constant-velocity'], 0.0, atol=1e-6)  # ns stamps
    np.testing.assert_allclose(score.errors['zero-velocity'], 0.5 * horizon_s, rtol=1e-6)
    assert (score.scored[:-1] >= score.scored[1:]).all() and score.scored[-1] > 0
    assert len(score.labels) == score.scored[0] + int(np.ceil(0.04 * 30))  # last ticks unscored
    assert set(score.labels) <= set(taxonomy.CLASSES) | {taxonomy.UNKNOWN}


def test_label_statistics():
    score = StreamScore('x', {}, np.zeros(1), ('walking',) * 6 + ('still',) * 3 + ('walking',),
                        30.0)
    assert score.label_changes_per_minute == pytest.approx(4.0)
    assert score.label_shares() == {'walking': 0.7, 'still': 0.3}


def test_the_first_label_and_the_changes_after_it():
    """Three ticks unknown (2 s), then walking, still, walking over the next 6 s: one
    change out of unknown, then two in 6 s (20 per minute); all three in 8 s."""
    labels = (taxonomy.UNKNOWN,) * 3 + ('walking',) * 3 + ('still',) * 2 + ('walking',)
    stamps = (0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.0, 8.0)
    score = StreamScore('x', {}, np.zeros(1), labels, 8.0, stamps)
    assert score.first_label_s == pytest.approx(2.0)
    assert score.changes_after_first_label_per_minute == pytest.approx(20.0)
    assert score.label_changes_per_minute == pytest.approx(22.5)
    never = StreamScore('y', {}, np.zeros(1), (taxonomy.UNKNOWN,) * 4, 3.0, (0.0, 1.0, 2.0, 3.0))
    assert never.first_label_s is None and never.changes_after_first_label_per_minute is None


def write_take(path, frames):
    path.parent.mkdir(parents=True, exist_ok=True)
    text = '\n'.join(','.join(f'{v:.6f}' for v in row) for row in frames) + '\n'
    path.write_bytes(lzma.compress(text.encode()))


def test_evaluate_scores_s5_and_the_real_recordings(taxonomy_model, tmp_path):
    rng = np.random.default_rng(0)
    for take in ('walking_1', 'walkingdog_2', 'eating_1'):
        frames = rng.normal(scale=0.05, size=(150, 99)).cumsum(axis=0) * 0.1
        frames[:, :3] = np.linspace(0.0, 400.0, 150)[:, None] * [1.0, 0.0, 0.0]
        write_take(tmp_path / 'h36m' / 'S5' / f'{take}.txt.xz', frames)
    ticks = np.arange(60) * 333_333                      # 30 Hz in 100 ns ticks
    positions = standing_pose()[None] + rng.normal(0.0, 0.002, (60, 25, 3))
    positions = positions[..., [0, 2, 1]]                 # y up, as Kinect v2's camera space
    write_kinect_v2_csv(tmp_path / 'real_sensors' / 'kinect_v2_laban' / 'Ges00_test.csv',
                        ticks, positions, np.full((60, 25), 2))
    out = tmp_path / 'people.json'
    png = tmp_path / 'confusion.png'
    assert evaluate.main(['--dataset', 'h36m-cmu-positions', '--data-dir', str(tmp_path),
                          '--model', str(taxonomy_model), '--json', str(out),
                          '--confusion', str(png)]) == 0
    record = json.loads(out.read_text())
    assert [m['condition'] for m in record['motion']] == ['clean', 'kinect', 'kinect-still']
    assert {w['name'] for w in record['walking']} == {'S5/walking_1', 'S5/walkingdog_2'}
    (sensor,) = record['sensors']
    assert sensor['name'].endswith('Ges00_test') and sensor['ticks'] > 0
    assert set(sensor['errors']) == {'NGC', 'network alone', 'zero-velocity',
                                     'constant-velocity'}
    assert 0.0 <= record['walking_share'] <= 1.0 and png.stat().st_size > 0
    assert all(d['kind'] in ('start', 'stop') for d in record['walk_change_delays'])
    recognition = record['recognition']
    assert recognition['class_names'] == list(taxonomy.CLASSES)
    assert np.sum(recognition['confusion']) > 0


def test_the_validation_split_scores_s11_and_never_reads_s5(taxonomy_model, tmp_path, capsys):
    """``--split validation`` streams the validation subject's takes (S11, the ones to
    choose a training on) and no S5 file: the tree has S11 only; a confusion matrix (of
    the test subject) is refused."""
    rng = np.random.default_rng(1)
    for take in ('walking_1', 'eating_2'):
        frames = rng.normal(scale=0.05, size=(150, 99)).cumsum(axis=0) * 0.1
        frames[:, :3] = np.linspace(0.0, 400.0, 150)[:, None] * [1.0, 0.0, 0.0]
        write_take(tmp_path / 'h36m' / 'S11' / f'{take}.txt.xz', frames)
    out = tmp_path / 'people.json'
    assert evaluate.main(['--dataset', 'h36m-cmu-positions', '--data-dir', str(tmp_path),
                          '--model', str(taxonomy_model), '--split', 'validation',
                          '--json', str(out)]) == 0
    record = json.loads(out.read_text())
    assert (record['split'], record['subject']) == ('validation', 11)
    assert [w['name'] for w in record['walking']] == ['S11/walking_1']
    assert {m['source'] for m in record['motion']} == {'H3.6M S11'}
    assert record['bounds'] == [] and set(record['walking_share_by_view'])
    assert 'H3.6M S11' in capsys.readouterr().out
    assert evaluate.main(['--dataset', 'h36m-cmu-positions', '--data-dir', str(tmp_path),
                          '--model', str(taxonomy_model), '--split', 'validation',
                          '--confusion', str(tmp_path / 'c.png')]) == 2
    assert '--confusion' in capsys.readouterr().err


def test_evaluate_refuses_a_model_without_the_taxonomys_layout(tiny_checkpoint, tmp_path,
                                                                capsys):
    assert evaluate.main(['--dataset', 'h36m-cmu-positions', '--data-dir', str(tmp_path),
                          '--model', str(tiny_checkpoint)]) == 2
    assert 'ntu-25' in capsys.readouterr().err


def test_the_walking_share_counts_the_ticks_where_the_person_walks():
    def take(labels: str) -> StreamScore:
        names = {'w': 'walking', 's': 'standing', 'u': 'unknown'}
        return StreamScore('t', {}, np.zeros(1), tuple(names[c] for c in labels), 1.0)

    # Take 1 walks on its first 4 ticks (3 said walking), stands on 2 (1 said walking);
    # take 2 walks on all 4 ticks (2 said walking).
    walking = [take('wwuwws'), take('wsww')]
    walks = [np.array([1, 1, 1, 1, 0, 0], bool), np.ones(4, bool)]
    results = PeopleResults([], None, walking, [], walks)
    assert results.walking_share() == pytest.approx(6 / 8)
    assert results.take_share() == pytest.approx(7 / 10)


def test_change_delays_time_the_label_from_each_walk_start_and_stop():
    """Ticks every 0.1 s: stands 0-1.4 s, walks 1.5-2.9 s, stands 3.0-4.4 s, walks
    4.5-4.7 s (too short: no change counted), stands to 6.0 s. The label says walking from
    1.8 s (0.3 s after the start) and stops saying it at 3.5 s (0.5 s after the stop); the
    last stand is too short after a short walk to count either."""
    from ngc_ros.evaluation.people_benchmark import change_delays, delay_summary
    stamps = np.round(np.arange(61) * 0.1, 6)
    walks = ((stamps >= 1.5) & (stamps < 3.0)) | ((stamps >= 4.5) & (stamps < 4.8))
    said = np.where((stamps >= 1.8) & (stamps < 3.5), 'walking', 'standing')
    score = StreamScore('S5/walking_1', {}, np.zeros(1), tuple(said), 6.0, tuple(stamps))
    delays = change_delays(score, walks)
    assert [(d.kind, round(d.delay_s, 6)) for d in delays] == [('start', 0.3), ('stop', 0.5)]
    never = StreamScore('t', {}, np.zeros(1), ('standing',) * 61, 6.0, tuple(stamps))
    (start, stop) = change_delays(never, walks)
    assert start.delay_s is None and stop.delay_s == 0.0
    line = delay_summary(delays + [start])
    assert 'after a walk starts (2 changes) median 0.30 s' in line
    assert 'not followed within the stretch 1' in line


def test_a_slowed_walk_is_labelled_by_the_walking_rule_at_its_own_speed():
    """A pelvis travelling at 0.5 m/s, labelled walking, then sitting: at 0.8 of its pace
    (0.4 m/s) it still walks; at half its pace (0.25 m/s, under the rule's 0.3) it stands;
    other classes keep their labels either way."""
    fps, frames = 50.0, 300
    positions = np.zeros((frames, 25, 3))
    positions[:, :, 0] = (0.5 / fps) * np.arange(frames)[:, None]
    walking, sitting = taxonomy.class_index('walking'), taxonomy.class_index('sitting')
    labels = np.where(np.arange(frames) < 200, walking, sitting)
    clip = LabelledClip(positions, labels, fps, 'walker')
    faster = slowed(clip, 0.8)
    assert faster.fps == pytest.approx(40.0)
    np.testing.assert_array_equal(faster.labels, labels)
    slow = slowed(clip, 0.5)
    assert slow.fps == pytest.approx(25.0)
    np.testing.assert_array_equal(slow.labels[:200], taxonomy.class_index('standing'))
    np.testing.assert_array_equal(slow.labels[200:], sitting)
