"""Evaluation protocols on tiny H3.6M / CMU trees whose errors can be computed by hand.

In the synthetic recordings one joint turns about z by ``theta(n) = c * n^2``
(raw frame ``n``), so its only changing Euler angle is ``-theta``; the root
moves and turns (both must be ignored) and one other joint holds a constant
non-zero rotation (a constant dimension, to be excluded). At 25 fps the
downsampled frame ``m`` is raw frame ``2 m``, so ``theta = 4 c m^2``.
"""
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import torch
from dataset_files import write_frames
from model_helpers import make_meta, small_config

from ngc_ros.cli.evaluate import main
from ngc_ros.data import h36m
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON
from ngc_ros.data.ntu import read_skeleton, split
from ngc_ros.evaluation.checkpoint import CheckpointClassifier
from ngc_ros.evaluation.metrics import (
    PredictionShapeError,
    euler_angle_error,
    euler_channels,
    mean_joint_position_error,
    used_euler_dims,
)
from ngc_ros.evaluation.motion import evaluate_cmu, evaluate_h36m
from ngc_ros.evaluation.predictors import ConstantVelocity, ZeroVelocity
from ngc_ros.evaluation.recognition import (
    body_windows,
    classify_sample,
    evaluate_ntu,
    top1_accuracy,
)
from ngc_ros.evaluation.sequences import (
    SequenceTooShortError,
    cmu_start_indices,
    h36m_sequences,
    h36m_start_indices,
    horizon_frame,
    horizons_within,
)
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner

# Raw (50 Hz) lengths and the turning speed c of each synthetic recording.
H36M_RAW = {1: 420, 2: 401}  # 210 and 201 frames at 25 fps
H36M_C = {1: 5e-6, 2: 3e-6}
# Martinez et al.'s draws for lengths 210 / 201, computed once with the literal
# find_indices_srnn loop: RandomState(1234567890), randint(16, T - 150),
# alternating subaction 1, 2.
H36M_STARTS = [18, 28, 49, 30, 25, 20, 48, 32]
CMU_RAW = {1: 240, 2: 200}  # 120 and 100 frames after downsampling
CMU_C = {1: 4e-5, 2: 6e-5}
# Mao et al.'s draws, RandomState(1234567890) per file, randint(0, T - 75).
CMU_STARTS = {1: [2, 38, 12, 33, 43, 41, 14, 9], 2: [2, 6, 15, 12, 19, 1, 11, 9]}

H36M_HIP = 3 + 3 * H36M_SKELETON.joint_names.index('RightUpLeg')  # first of its 3 values
H36M_NECK = 3 + 3 * H36M_SKELETON.joint_names.index('Neck')
CMU_HIP = 3 + 3 * CMU_LI_SKELETON.joint_names.index('LeftUpLeg')
RIGHT_THIGH, RIGHT_SHIN = 442.894612, 454.206447



def turning_frames(raw_count: int, width: int, turning: int, c: float) -> np.ndarray:
    """Root x = raw frame number, root turning about y, ``turning`` joint at theta = c n^2."""
    n = np.arange(raw_count, dtype=float)
    frames = np.zeros((raw_count, width))
    frames[:, 0] = n
    frames[:, 4] = 1e-3 * n
    frames[:, turning + 2] = c * n ** 2
    return frames


def theta(c: float, m: np.ndarray) -> np.ndarray:
    """The turning angle at downsampled frame ``m``."""
    return 4.0 * c * np.asarray(m, dtype=float) ** 2


@pytest.fixture
def h36m_dir(tmp_path: Path) -> Path:
    for sub, raw in H36M_RAW.items():
        frames = turning_frames(raw, 99, H36M_HIP, H36M_C[sub])
        frames[:, H36M_NECK] = 0.3
        write_frames(tmp_path / 'S5' / f'walking_{sub}.txt', frames)
    return tmp_path


@pytest.fixture
def cmu_dir(tmp_path: Path) -> Path:
    for n, raw in CMU_RAW.items():
        write_frames(tmp_path / 'test' / 'walking' / f'walking_{n}.txt',
                     turning_frames(raw, 117, CMU_HIP, CMU_C[n]))
    return tmp_path


def h36m_zero_velocity_euler(k: np.ndarray) -> np.ndarray:
    """Mean over the 8 sequences of |theta(s + 50 + k) - theta(s + 49)|."""
    return np.mean([theta(H36M_C[i % 2 + 1], s + 50 + k) - theta(H36M_C[i % 2 + 1], s + 49)
                    for i, s in enumerate(H36M_STARTS)], axis=0)


def test_horizons():
    assert horizons_within(10) == (80, 160, 320, 400)
    assert horizons_within(25) == (80, 160, 320, 400, 560, 1000)
    assert [horizon_frame(ms) for ms in horizons_within(25)] == [1, 3, 7, 9, 13, 24]


def test_h36m_seed_indices_are_martinez_draws():
    assert h36m_start_indices(210, 201) == list(zip([1, 2] * 4, H36M_STARTS, strict=True))


def test_h36m_sequences_cut_the_expected_frames(h36m_dir):
    recordings = h36m.load_h36m(h36m_dir, [5], ['walking'])
    seqs = h36m_sequences(recordings, 'walking', 10)
    assert seqs.observed.shape == (8, 50, 99) and seqs.target.shape == (8, 10, 99)
    assert seqs.origins == tuple(((5, 'walking', i % 2 + 1), s)
                                 for i, s in enumerate(H36M_STARTS))
    starts = np.array(H36M_STARTS)
    # Value 0 is the raw frame number: observed = 25 fps frames s .. s+49, then the target.
    np.testing.assert_array_equal(seqs.observed[:, 0, 0], 2 * starts)
    np.testing.assert_array_equal(seqs.observed[:, -1, 0], 2 * (starts + 49))
    np.testing.assert_array_equal(seqs.target[:, :, 0], 2 * (starts[:, None] + 50 + np.arange(10)))


def test_only_varying_joint_dimensions_are_scored(h36m_dir):
    seqs = h36m_sequences(h36m.load_h36m(h36m_dir, [5], ['walking']), 'walking', 10)
    used = used_euler_dims(euler_channels(seqs.target))
    # Root position and rotation vary but are global; the neck is constant.
    for row in used:
        assert np.flatnonzero(row).tolist() == [H36M_HIP + 2]


def test_zero_velocity_errors_match_hand_computation(h36m_dir):
    seqs = h36m_sequences(h36m.load_h36m(h36m_dir, [5], ['walking']), 'walking', 10)
    predicted = ZeroVelocity().predict(seqs.observed, 10)
    k = np.arange(10)
    per_sequence = euler_angle_error(predicted, seqs.target)
    assert per_sequence.shape == (8, 10)
    np.testing.assert_allclose(per_sequence.mean(axis=0), h36m_zero_velocity_euler(k), rtol=1e-6)
    # Only the right leg moves: the knee at radius RIGHT_THIGH from the hip, the
    # ankle and both toe joints at RIGHT_THIGH + RIGHT_SHIN; averaged over 32 joints.
    deltas = np.array([theta(H36M_C[i % 2 + 1], s + 50 + k) - theta(H36M_C[i % 2 + 1], s + 49)
                       for i, s in enumerate(H36M_STARTS)])
    chords = 2 * np.sin(deltas / 2) * (RIGHT_THIGH + 3 * (RIGHT_THIGH + RIGHT_SHIN)) / 32
    np.testing.assert_allclose(mean_joint_position_error(predicted, seqs.target, H36M_SKELETON),
                               chords, rtol=1e-6)


def test_h36m_long_term_benchmark(h36m_dir):
    results = evaluate_h36m(ZeroVelocity(), h36m_dir, ['walking'], target_length=25)
    assert results.horizons_ms == (80, 160, 320, 400, 560, 1000)
    row = results.table('euler')['walking']
    expected = h36m_zero_velocity_euler(np.array([1, 3, 7, 9, 13, 24]))
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)
    assert results.average('euler') == row  # one action: the average is that action


def test_constant_velocity_error_is_independent_of_the_start(h36m_dir):
    # theta is quadratic, so extrapolating the last step misses by 4 c (j^2 + j).
    results = evaluate_h36m(ConstantVelocity(), h36m_dir, ['walking'], target_length=10)
    j = np.array([2, 4, 8, 10])
    expected = 4 * np.mean([H36M_C[1], H36M_C[2]]) * (j ** 2 + j)
    row = results.table('euler')['walking']
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)


def test_cmu_benchmark_draws_eight_sequences_per_file(cmu_dir):
    assert cmu_start_indices(120) == CMU_STARTS[1]
    assert cmu_start_indices(100) == CMU_STARTS[2]
    results = evaluate_cmu(ZeroVelocity(), cmu_dir, ['walking'], target_length=25)
    k = np.array([1, 3, 7, 9, 13, 24])
    expected = np.mean([theta(CMU_C[n], s + 50 + k) - theta(CMU_C[n], s + 49)
                        for n, starts in CMU_STARTS.items() for s in starts], axis=0)
    row = results.table('euler')['walking']
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)


def test_cmu_validation_split_is_the_protocol_on_the_held_out_training_file(cmu_dir, capsys):
    """--split validation: the same eight draws, on train/walking_2 only (training's
    held-out file); the test files are not read."""
    (cmu_dir / 'test').rename(cmu_dir / 'train')
    results = evaluate_cmu(ZeroVelocity(), cmu_dir, ['walking'], 25, split='validation')
    k = np.array([1, 3, 7, 9, 13, 24])
    expected = np.mean([theta(CMU_C[2], s + 50 + k) - theta(CMU_C[2], s + 49)
                        for s in CMU_STARTS[2]], axis=0)
    row = results.table('euler')['walking']
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)
    assert main(['--dataset', 'cmu-li', '--data-dir', str(cmu_dir), '--split', 'validation',
                 '--model', 'zero-velocity']) == 0
    assert 'skipped (no validation files' in capsys.readouterr().err
    assert main(['--dataset', 'cmu-li', '--data-dir', str(cmu_dir), '--model',
                 'zero-velocity']) == 2
    assert 'no cmu-li test files' in capsys.readouterr().err
    assert main(['--dataset', 'ntu', '--data-dir', str(cmu_dir), '--split', 'validation',
                 '--model', 'zero-velocity']) == 2
    assert '--split validation applies to --dataset h36m or cmu-li' in capsys.readouterr().err


def test_h36m_validation_split_is_subject_11_every_tenth_sequence(h36m_dir, capsys):
    """--split validation: S11 (training's held-out subject), starts 0, 10, 20, ... while
    60 frames fit in every file present, subactions in order; S5 is not read, and a
    subaction this copy lacks is left out (the release lacks S11/sittingdown_1)."""
    (h36m_dir / 'S5').rename(h36m_dir / 'S11')
    results = evaluate_h36m(ZeroVelocity(), h36m_dir, ['walking'], 10, split='validation')
    lengths = {sub: len(range(0, raw, 2)) for sub, raw in H36M_RAW.items()}
    starts = {sub: range(0, n - 60 + 1, 10) for sub, n in lengths.items()}
    assert results.origins['walking'] == tuple(
        ((11, 'walking', sub), s) for sub, sub_starts in starts.items() for s in sub_starts)
    k = np.array([1, 3, 7, 9])
    expected = np.mean([theta(H36M_C[sub], s + 50 + k) - theta(H36M_C[sub], s + 49)
                        for sub, sub_starts in starts.items() for s in sub_starts], axis=0)
    row = results.table('euler')['walking']
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)
    assert results.dataset == 'h36m (S11, dense)'
    (h36m_dir / 'S11' / 'walking_2.txt').unlink()
    alone = evaluate_h36m(ZeroVelocity(), h36m_dir, ['walking'], 10, split='validation')
    assert {key for key, _ in alone.origins['walking']} == {(11, 'walking', 1)}
    assert main(['--dataset', 'h36m', '--data-dir', str(h36m_dir), '--split', 'validation',
                 '--actions', 'walking', '--model', 'zero-velocity']) == 0
    assert 'h36m (S11, dense)' in capsys.readouterr().out
    with pytest.raises(ValueError, match='unknown H3.6M split'):
        evaluate_h36m(ZeroVelocity(), h36m_dir, ['walking'], 10, split='train')


def test_dense_cmu_sequences_start_every_tenth_frame_of_every_file(cmu_dir, capsys):
    """--dense: starts 0, 10, 20, ... while 75 frames fit, in every file; zero velocity's
    error is the mean over exactly those sequences (the downsampled files hold 120 and
    100 frames: starts 0..40 and 0..20)."""
    results = evaluate_cmu(ZeroVelocity(), cmu_dir, ['walking'], 25, dense=True)
    starts = {1: range(0, 46, 10), 2: range(0, 26, 10)}
    assert results.origins['walking'] == tuple(
        (('walking', n), s) for n, file_starts in starts.items() for s in file_starts)
    k = np.array([1, 3, 7, 9, 13, 24])
    expected = np.mean([theta(CMU_C[n], s + 50 + k) - theta(CMU_C[n], s + 49)
                        for n, file_starts in starts.items() for s in file_starts], axis=0)
    row = results.table('euler')['walking']
    np.testing.assert_allclose([row[ms] for ms in results.horizons_ms], expected, rtol=1e-6)
    assert results.dataset == 'cmu (dense)'
    out = cmu_dir / 'dense.json'
    assert main(['--dataset', 'cmu-li', '--data-dir', str(cmu_dir), '--model',
                 'zero-velocity', '--dense', '--json', str(out)]) == 0
    assert 'not the published protocol' in capsys.readouterr().out
    assert json.loads(out.read_text())['dense'] is True
    for refused, message in ((['--markdown', str(cmu_dir / 't.md')], 'not --dense'),
                             (['--dataset', 'h36m'], '--dense applies to --dataset cmu-li')):
        args = ['--dataset', 'cmu-li', '--data-dir', str(cmu_dir), '--model',
                'zero-velocity', '--dense', *refused]
        assert main(args) == 2
        assert message in capsys.readouterr().err


def test_short_recordings_and_bad_predictions_are_reported(tmp_path):
    with pytest.raises(SequenceTooShortError, match=r'subaction 1 \(166 frames'):
        h36m_start_indices(166, 300)
    h36m_start_indices(167, 167)
    write_frames(tmp_path / 'test' / 'soccer' / 'soccer_1.txt', np.zeros((150, 117)))
    with pytest.raises(SequenceTooShortError, match=r'soccer_1\.txt: a CMU file of 75 frames'):
        evaluate_cmu(ZeroVelocity(), tmp_path, ['soccer'])
    target = np.zeros((8, 10, 99))
    with pytest.raises(PredictionShapeError, match=r'\(8, 9, 99\)'):
        euler_angle_error(np.zeros((8, 9, 99)), target)
    with pytest.raises(PredictionShapeError, match='NaN'):
        euler_angle_error(np.full((8, 10, 99), np.nan), target)


@dataclass
class Sample:
    """A stand-in for ngc_ros.data.ntu.NtuSkeleton with the two fields the accuracy reads."""

    joints: np.ndarray
    action: int


class MeanXClassifier:
    """Votes for the class written into joint 0's camera x (y once turned z-up) of a window:
    log probability 0 for it, -1 for the others, over 3 classes."""

    name = 'mean-x'

    def log_scores(self, observed: np.ndarray) -> np.ndarray:
        votes = np.rint(observed[:, :, 0, 1].mean(axis=1)).astype(int)
        scores = np.full((len(observed), 3), -1.0)
        scores[np.arange(len(observed)), votes] = 0.0
        return scores


def test_ntu_windows_cover_every_present_frame_of_both_bodies():
    joints = np.zeros((10, 2, 25, 3))
    joints[:, 0, 0, 0] = np.arange(10) + 1
    joints[:, 0, 0, 1] = 2.0   # camera y is up: z once turned to the z-up convention
    joints[3:5, 1] = -1.0      # the second person is seen in frames 3 and 4 only
    windows = body_windows(joints, 4)
    assert windows.shape == (7 + 1, 4, 25, 3)
    np.testing.assert_array_equal(windows[0, :, 0, 1], [1, 2, 3, 4])
    np.testing.assert_array_equal(windows[6, :, 0, 1], [7, 8, 9, 10])
    np.testing.assert_array_equal(windows[0, :, 0, 2], [2, 2, 2, 2])
    np.testing.assert_array_equal(windows[7, :, 0, 1], [-1, -1, -1, -1])   # padded body 2
    gapped = joints.copy()
    gapped[2:6, 0] = 0.0       # body 0 not tracked in frames 2-5: those frames are dropped
    np.testing.assert_array_equal(body_windows(gapped[:, :1], 4, 2)[:, :, 0, 1],
                                  [[1, 2, 7, 8], [7, 8, 9, 10]])
    with pytest.raises(ValueError, match=r'\(frames >= 1, bodies, 25, 3\)'):
        body_windows(np.zeros((5, 1, 20, 3)), 4)
    with pytest.raises(ValueError, match='no frame with a body'):
        body_windows(np.zeros((5, 2, 25, 3)), 4)


def test_a_sample_is_classified_from_the_evidence_of_all_its_windows():
    joints = np.zeros((12, 2, 25, 3))
    joints[:, 0, 0, 0] = 2.0                 # 9 windows vote for class 2...
    joints[:, 1, 0, 0] = 1.0
    joints[:6, 1, 0, 0] = 0.0                # ...6 frames of body 2 (3 windows) for class 1
    joints[:6, 1, 0, 1] = 0.0
    assert classify_sample(MeanXClassifier(), joints, tau=4, batch_size=5) == 2
    joints[:, 1, 0, 0] = 1.0                 # now 9 windows each: the tie goes to class 1
    assert classify_sample(MeanXClassifier(), joints, tau=4) == 1


def test_top1_accuracy_counts_zero_based_classes():
    samples = []
    for i in range(10):
        joints = np.zeros((6, 1, 25, 3))
        joints[:, 0, 0, 0] = i % 3  # the classifier will answer i % 3
        joints[:, 0, 1, 0] = 1.0    # a tracked body even where joint 0 is at 0
        samples.append(Sample(joints, action=i % 3 + 1 if i < 7 else 1 + (i % 3 + 1) % 3))
    samples.append(Sample(np.zeros((6, 2, 25, 3)), action=1))   # nobody in any frame
    result = top1_accuracy(MeanXClassifier(), samples, tau=4)
    assert result.accuracy == pytest.approx(0.7)
    assert (result.scored, result.without_body) == (10, 1)


def test_cli_writes_json_and_prints_the_table(h36m_dir, tmp_path, capsys):
    out = tmp_path / 'result.json'
    code = main(['--dataset', 'h36m', '--data-dir', str(h36m_dir), '--actions', 'walking',
                 '--model', 'zero-velocity', '--json', str(out)])
    assert code == 0
    record = json.loads(out.read_text())
    assert record['dataset'] == 'h36m' and record['model'] == 'zero-velocity'
    assert record['metric'] == 'euler' and record['horizons_ms'] == [80, 160, 320, 400]
    expected = h36m_zero_velocity_euler(np.array([1, 3, 7, 9]))
    row = record['results']['walking']
    np.testing.assert_allclose([row[str(ms)] for ms in (80, 160, 320, 400)], expected, rtol=1e-6)
    assert record['average'] == record['results']['walking']
    table = capsys.readouterr().out
    assert 'walking' in table and 'average' in table and 'zero-velocity' in table
    assert f'{expected[0]:.3f}' in table


@pytest.mark.parametrize('args, message', [
    (['--dataset', 'h36m', '--data-dir', 'MISSING', '--model', 'zero-velocity'],
     'data directory not found'),
    (['--dataset', 'h36m', '--data-dir', 'DIR', '--actions', 'jogging', '--model', 'zero-velocity'],
     "unknown H3.6M action 'jogging'"),
    (['--dataset', 'cmu', '--data-dir', 'DIR', '--model', 'no-such.pt'],
     'neither a baseline'),
    (['--dataset', 'ntu', '--data-dir', 'DIR', '--model', 'zero-velocity'],
     'needs a checkpoint'),
])
def test_cli_reports_bad_input_with_exit_code_2(h36m_dir, capsys, args, message):
    args = [str(h36m_dir) if a == 'DIR' else str(h36m_dir / 'missing') if a == 'MISSING' else a
            for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and 'Traceback' not in err


def test_cli_help_lists_models_and_layouts(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(['--help'])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert 'zero-velocity' in text and 'S5/{action}_{1,2}.txt' in text



def save_tiny_model(path: Path, **meta_changes) -> Path:
    """A random-init checkpoint; ``meta_changes`` set representation, joints, normalisation."""
    torch.manual_seed(0)
    config = small_config(**meta_changes.pop('config'))
    return save_checkpoint(path, NGCNet(config).eval(), make_meta(config, **meta_changes))


def test_cli_feeds_an_expmap_checkpoint_the_last_tau_frames(h36m_dir, tmp_path):
    path = save_tiny_model(
        tmp_path / 'expmap.pt', config=dict(num_joints=33, tau=10, horizon=10, edges=()),
        representation='expmap', root_relative=False, canonical_heading=False,
        norm_mean=(0.0, 0.0, 0.0), norm_std=(1.0, 1.0, 1.0), heading_joints=(0, 0, 0))
    out = tmp_path / 'expmap.json'
    assert main(['--dataset', 'h36m', '--data-dir', str(h36m_dir), '--actions', 'walking',
                 '--model', str(path), '--json', str(out)]) == 0
    record = json.loads(out.read_text())
    assert record['model'] == 'expmap'
    # The same numbers by hand: triples of the last 10 observed frames in, 99 values out.
    seqs = h36m_sequences(h36m.load_h36m(h36m_dir, [5], ['walking']), 'walking', 10)
    future = ModelRunner.from_checkpoint(path).predict(
        seqs.observed[:, -10:].reshape(8, 10, 33, 3)).reshape(8, 10, 99)
    per_sequence = euler_angle_error(future, seqs.target)[:, [1, 3, 7, 9]]
    row = record['results']['walking']
    np.testing.assert_allclose([row[str(ms)] for ms in (80, 160, 320, 400)],
                               per_sequence.mean(axis=0), rtol=1e-9)
    # Each of the eight sequences, with where it starts, as the mean is made of.
    sequences = record['sequences']['walking']
    assert [s['start'] for s in sequences] == list(H36M_STARTS)
    assert [s['recording'] for s in sequences] == [[5, 'walking', i % 2 + 1] for i in range(8)]
    np.testing.assert_allclose([[s['errors'][str(ms)] for ms in (80, 160, 320, 400)]
                                for s in sequences], per_sequence, rtol=1e-9)


def test_cli_refuses_checkpoints_that_do_not_fit_the_protocol(h36m_dir, tmp_path, capsys):
    args = ['--dataset', 'h36m', '--data-dir', str(h36m_dir), '--actions', 'walking', '--model']
    positions = save_tiny_model(tmp_path / 'positions.pt', config={})
    assert main([*args, str(positions)]) == 2
    assert "need a model trained on exp-maps; this one uses 'positions'" in capsys.readouterr().err
    cmu = save_tiny_model(
        tmp_path / 'cmu.pt', config=dict(num_joints=39, tau=10, horizon=10, edges=()),
        representation='expmap', root_relative=False, canonical_heading=False,
        heading_joints=(0, 0, 0))
    assert main([*args, str(cmu)]) == 2
    assert 'trained on 39 triples per frame' in capsys.readouterr().err


@pytest.mark.parametrize('refit', [True, False])
def test_a_refit_checkpoint_scored_on_the_validation_split_is_flagged(cmu_dir, tmp_path,
                                                                      capsys, refit):
    """A refit trained on the held-out files: scoring it there is said to measure seen
    data; a checkpoint that held them out is scored without a word."""
    (cmu_dir / 'test').rename(cmu_dir / 'train')
    path = save_tiny_model(
        tmp_path / 'cmu.pt', config=dict(num_joints=39, tau=10, horizon=25, edges=()),
        representation='expmap', root_relative=False, canonical_heading=False,
        heading_joints=(0, 0, 0), training={'refit': refit})
    assert main(['--dataset', 'cmu-li', '--data-dir', str(cmu_dir), '--split', 'validation',
                 '--actions', 'walking', '--model', str(path)]) == 0
    err = capsys.readouterr().err
    assert ('cmu was refit on the held-out training files' in err) == refit


def write_ntu_sample(path: Path, joints: np.ndarray) -> None:
    """One tracked body per frame in the NTU .skeleton text layout."""
    lines = [str(len(joints))]
    for frame in joints:
        lines += ['1', '72057594037931101 0 1 1 1 1 0 0.01 0.02 2', '25']
        lines += [f'{x:.6f} {y:.6f} {z:.6f} 0 0 0 0 0 0 0 0 2' for x, y, z in frame]
    path.write_text('\n'.join(lines) + '\n')


NTU_HEADING = dict(heading_joints=(0, 12, 16), up_axis='y')  # spine base, left/right hip


def test_ntu_accuracy_uses_each_protocols_test_split(tmp_path):
    rng = np.random.default_rng(5)
    # P1 trains under CS, C2 trains under CV: CS tests {b, c}, CV tests {a, c}.
    for name in ('S001C001P001R001A001', 'S001C002P003R001A002', 'S001C001P003R001A003'):
        write_ntu_sample(tmp_path / f'{name}.skeleton', rng.normal(size=(9, 25, 3)))
    path = save_tiny_model(tmp_path / 'ntu.pt', config=dict(num_joints=25, edges=()),
                           **NTU_HEADING)
    classifier = CheckpointClassifier(ModelRunner.from_checkpoint(path), 'ntu')
    accuracies = evaluate_ntu(classifier, tmp_path, tau=6)
    paths = sorted(tmp_path.glob('*.skeleton'))
    for protocol in ('CS', 'CV'):
        test = split(paths, protocol)[1]
        assert len(test) == 2
        assert accuracies[protocol] == top1_accuracy(classifier, map(read_skeleton, test), 6,
                                                     stride=3)
        assert accuracies[protocol].scored == 2 and accuracies[protocol].without_body == 0


def test_a_protocol_left_without_readable_test_samples_is_named(tmp_path):
    rng = np.random.default_rng(6)
    write_ntu_sample(tmp_path / 'S001C001P001R001A001.skeleton', rng.normal(size=(9, 25, 3)))
    (tmp_path / 'S001C002P003R001A002.skeleton').write_text('')     # the only CS test file
    path = save_tiny_model(tmp_path / 'ntu.pt', config=dict(num_joints=25, edges=()),
                           **NTU_HEADING)
    classifier = CheckpointClassifier(ModelRunner.from_checkpoint(path), 'ntu')
    with pytest.raises(ValueError, match=r': CS: no NTU samples with a body to evaluate '
                                         r'\(0 without one\) \(1 test files; skipped: .*1 '
                                         r'unreadable \(S001C002P003R001A002.skeleton\)\)'):
        evaluate_ntu(classifier, tmp_path, tau=6, protocols=['CS'])


def test_checkpoint_classifier_sees_windows_in_the_body_frame(tmp_path):
    path = save_tiny_model(tmp_path / 'ntu.pt', config=dict(num_joints=25, num_classes=60,
                                                           edges=()), **NTU_HEADING)
    classifier = CheckpointClassifier(ModelRunner.from_checkpoint(path), 'ntu')
    windows = np.random.default_rng(2).normal(size=(40, 6, 25, 3))
    shifted = windows + np.array([3.0, -1.0, 2.0])  # the person stands elsewhere
    labels = classifier.classify(windows)
    assert len(np.unique(labels)) > 1  # the random model does tell windows apart
    np.testing.assert_array_equal(classifier.classify(shifted), labels)


def expmap_model(path: Path, class_names: tuple[str, ...], triples: int, horizon: int
                 ) -> Path:
    """A random-init exp-map checkpoint of ``triples`` values-triples per frame."""
    return save_tiny_model(
        path, config=dict(num_joints=triples, tau=10, horizon=horizon, edges=(),
                          num_classes=len(class_names)),
        representation='expmap', root_relative=False, canonical_heading=False,
        heading_joints=(0, 0, 0), class_names=class_names,
        norm_mean=(0.0, 0.0, 0.0), norm_std=(1.0, 1.0, 1.0))


def cmu_expmap_model(path: Path, classes: int = 3) -> Path:
    """A random-init CMU exp-map checkpoint whose classes are the first actions of ACTIONS."""
    from ngc_ros.data import cmu_li
    return expmap_model(path, cmu_li.ACTIONS[:classes], 39, 25)


def test_cli_scores_models_side_by_side_with_the_published_rows(cmu_dir, tmp_path, capsys):
    # Only walking has test files: the other actions are skipped and named.
    model = cmu_expmap_model(tmp_path / 'ngc.pt')
    markdown, out = tmp_path / 'table.md', tmp_path / 'all.json'
    assert main(['--dataset', 'cmu', '--data-dir', str(cmu_dir), '--model', str(model),
                 'zero-velocity', '--markdown', str(markdown), '--json', str(out)]) == 0
    captured = capsys.readouterr()
    assert 'skipped (no test files' in captured.err and 'basketball' in captured.err
    runs = json.loads(out.read_text())['runs']
    assert [r['model'] for r in runs] == ['ngc', 'zero-velocity']
    zero = evaluate_cmu(ZeroVelocity(), cmu_dir, ['walking'], 25).table('euler')['walking']
    assert runs[1]['results']['walking'] == {str(ms): v for ms, v in zero.items()}
    text = markdown.read_text()
    assert '### walking' in text and '| zero-velocity |' in text
    # Table III has no walking column: no published row may appear under it.
    assert '(paper)' not in text


def test_markdown_puts_the_published_rows_under_their_action():
    from ngc_ros.evaluation.motion import MotionResults
    from ngc_ros.evaluation.published import published_rows
    from ngc_ros.evaluation.report import format_markdown_comparison
    horizons = (80, 160, 320, 400, 560, 1000)
    ours = MotionResults('cmu', 'ours', horizons, {'euler': {
        'jumping': dict(zip(horizons, (0.1, 0.5, 0.7, 0.9, 1.2, 1.5), strict=True))}})
    text = format_markdown_comparison([ours], 'euler', {'jumping': published_rows('jumping')})
    assert '| ours | **0.10** | 0.50 |' in text
    assert '| NGC-Seq2Seq (paper) | 0.16 | **0.45** | **0.61** | **0.82** | – | **1.46** |' in text
    assert '| Res-sup (paper) | 0.32 | 0.67 | 0.98 | 1.06 | – | 2.40 |' in text



def test_h36m_markdown_sets_table_ii_and_table_iv_beside_ours(h36m_dir, tmp_path, capsys):
    """evaluate --dataset h36m --markdown: Table II's rows under walking (as printed, Res-sup
    eating's 2.23 too), Table IV's lambda = 0.4 row beside the average."""
    from ngc_ros.evaluation.published import TABLE_II, table_ii_rows
    assert table_ii_rows('eating')['Res-sup (paper)'] == {80: 2.23, 160: 0.37, 320: 0.59,
                                                          400: 0.73}
    assert len(TABLE_II) == 10 and table_ii_rows('posing') == {}
    markdown = tmp_path / 'table2.md'
    assert main(['--dataset', 'h36m', '--data-dir', str(h36m_dir), '--actions', 'walking',
                 '--model', 'zero-velocity', '--markdown', str(markdown)]) == 0
    walking, average = markdown.read_text().split('### average over these actions')
    assert '| ZeroV (paper) | 0.39 | 0.68 | 0.99 | 1.15 |' in walking
    assert '| Sym-GNN (paper) | 0.17 | 0.31 | 0.50 | 0.60 |' in walking
    assert ('| NGC-Seq2Seq, Table IV lambda = 0.4 (paper) | 0.20 | 0.31 | 0.45 | 0.61 |'
            in average) and 'ZeroV (paper)' not in average
    zero = evaluate_h36m(ZeroVelocity(), h36m_dir, ['walking'], 10).average('euler')
    ratios = [zero[ms] / t for ms, t in zip((80, 160, 320, 400), (0.20, 0.31, 0.45, 0.61),
                                            strict=True)]
    line = (f'zero-velocity / NGC-Seq2Seq, Table IV lambda = 0.4 (paper): mean '
            f'{sum(ratios) / 4:.2f} ({" / ".join(f"{r:.2f}" for r in ratios)})')
    assert f'- {line}' in average and line in capsys.readouterr().out


def test_the_ratio_to_a_published_average_is_per_horizon_and_their_mean():
    from ngc_ros.evaluation.motion import MotionResults
    from ngc_ros.evaluation.report import ratio_lines
    horizons = (80, 160, 320, 400)
    ours = MotionResults('h36m', 'ours', horizons, {'euler': {
        'walking': dict(zip(horizons, (0.4, 0.62, 0.9, 1.83), strict=True))}})
    row = dict(zip(horizons, (0.20, 0.31, 0.45, 0.61), strict=True))
    assert ratio_lines([ours], 'euler', {'Table IV': row}) == [
        'ours / Table IV: mean 2.25 (2.00 / 2.00 / 2.00 / 3.00)']
    assert ratio_lines([ours], 'euler', {}) == []

def test_cmu_recognition_scores_every_window_and_whole_files(tmp_path):
    from ngc_ros.data import cmu_li
    from ngc_ros.evaluation.cmu_recognition import (
        evaluate_cmu_recognition,
        file_windows,
        plot_confusion,
    )
    rng = np.random.default_rng(3)
    lengths = {'basketball': 60, 'basketball_signal': 44, 'washwindow': 30}
    for action, raw in lengths.items():
        write_frames(tmp_path / 'test' / action / f'{action}_1.txt',
                     rng.normal(scale=0.3, size=(raw, 117)))
    runner = ModelRunner.from_checkpoint(cmu_expmap_model(tmp_path / 'ngc.pt', classes=2))
    results = evaluate_cmu_recognition(runner, tmp_path)
    assert results.unscored_actions == ('washwindow',)
    # Every window of every scored file, stride 1: 30 - 10 + 1 and 22 - 10 + 1 at 25 fps.
    assert results.confusion.sum() == 21 + 13
    recordings = cmu_li.load_cmu_li(tmp_path, 'test', ['basketball', 'basketball_signal'])
    correct = 0
    for (action, _), frames in recordings.items():
        inference = runner.infer(file_windows(frames, 10))
        truth = cmu_li.ACTIONS.index(action)
        np.testing.assert_array_equal(
            results.confusion[truth], np.bincount(inference.label_path[:, -1], minlength=2))
        evidence = np.log(inference.scores).sum(axis=0)
        assert results.sequences[f'{action}_1'] == cmu_li.ACTIONS[int(np.argmax(evidence))]
        correct += int(np.argmax(evidence)) == truth
    assert results.sequence_accuracy == correct / 2
    assert results.frame_accuracy == np.trace(results.confusion) / 34
    plot_confusion(results, tmp_path / 'confusion.png', 'tiny')
    assert (tmp_path / 'confusion.png').read_bytes()[:4] == b'\x89PNG'


def test_h36m_recognition_scores_every_window_of_every_s5_file_present(tmp_path):
    from ngc_ros.evaluation.cmu_recognition import file_windows
    from ngc_ros.evaluation.h36m_recognition import evaluate_h36m_recognition
    rng = np.random.default_rng(4)
    # 50 Hz files: 60 and 44 frames give 30 and 22 at 25 fps; eating has one file only.
    for name, raw in (('walking_1', 60), ('walking_2', 44), ('eating_2', 60)):
        write_frames(tmp_path / 'S5' / f'{name}.txt', rng.normal(scale=0.3, size=(raw, 99)))
    write_frames(tmp_path / 'S1' / 'smoking_1.txt', rng.normal(size=(60, 99)))
    classes = h36m.ACTIONS[:3]
    runner = ModelRunner.from_checkpoint(expmap_model(tmp_path / 'ngc.pt', classes, 33, 10))
    results = evaluate_h36m_recognition(runner, tmp_path)
    assert sorted(results.sequences) == ['S5/eating_2', 'S5/walking_1', 'S5/walking_2']
    assert 'smoking' in results.unscored_actions and 'walking' not in results.unscored_actions
    assert results.absent_files == ('S5/eating_1',)
    assert results.confusion.sum() == 21 + 13 + 21
    recordings = h36m.load_h36m(tmp_path, [5], ['walking', 'eating'], missing=[])
    expected = np.zeros((3, 3), dtype=np.int64)
    for (_, action, sub), frames in recordings.items():
        inference = runner.infer(file_windows(frames, 10))
        expected[classes.index(action)] += np.bincount(inference.label_path[:, -1],
                                                       minlength=3)
        evidence = np.log(inference.scores).sum(axis=0)
        assert results.sequences[f'S5/{action}_{sub}'] == classes[int(np.argmax(evidence))]
    np.testing.assert_array_equal(results.confusion, expected)
    with pytest.raises(ValueError, match='trained on its exp-maps'):
        evaluate_h36m_recognition(
            ModelRunner.from_checkpoint(cmu_expmap_model(tmp_path / 'cmu.pt')), tmp_path)


def test_evaluate_h36m_skips_the_actions_s5_lacks_and_says_so(tmp_path, capsys):
    rng = np.random.default_rng(5)
    for sub, raw in H36M_RAW.items():
        write_frames(tmp_path / 'S5' / f'walking_{sub}.txt', rng.normal(size=(raw, 99)))
    write_frames(tmp_path / 'S5' / 'eating_1.txt', rng.normal(size=(420, 99)))
    out = tmp_path / 'zero.json'
    assert main(['--dataset', 'h36m', '--data-dir', str(tmp_path), '--model',
                 'zero-velocity', '--json', str(out)]) == 0
    message = capsys.readouterr().err
    assert 'skipped (no test files' in message
    skipped = message.split('): ')[1].strip().split(', ')
    assert 'eating' in skipped and 'walking' not in skipped and len(skipped) == 14
    assert set(json.loads(out.read_text())['results']) == {'walking'}


def test_file_windows_are_consecutive_frames_as_triples():
    from ngc_ros.evaluation.cmu_recognition import file_windows
    frames = np.arange(5 * 117, dtype=float).reshape(5, 117)
    windows = file_windows(frames, 3)
    assert windows.shape == (3, 3, 39, 3)
    np.testing.assert_array_equal(windows[2, 0].ravel(), frames[2])
    np.testing.assert_array_equal(windows[0, 2].ravel(), frames[2])

