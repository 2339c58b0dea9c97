"""Our CMU Euler error against Li et al.'s own evaluation, on the real test files.

Li et al.'s code (which scored the Res-sup row of Table III) differs from the
Martinez et al. metric used here in two steps: values whose std over the whole
training data is below 1e-4 are replaced by the training mean in both ground truth
and prediction, and a value is scored when its ground-truth std over all 75 frames
(50 observed + 25 predicted) exceeds 1e-4, not over the 25 scored ones. Written
here independently of ``ngc_ros.evaluation.metrics`` (Rodrigues' formula and the
Euler decomposition per frame, as their evaluation describes), it must give our
numbers on the real files: then our Table III rows, including the jumping sequence
whose thumb flips, are scored as theirs were.
"""
import numpy as np
import pytest
from bag_helpers import CMU_LI, REPO

from ngc_ros.data import cmu_li
from ngc_ros.evaluation.checkpoint import CheckpointPredictor
from ngc_ros.evaluation.metrics import euler_angle_error
from ngc_ros.evaluation.predictors import ConstantVelocity, MotionPredictor, ZeroVelocity
from ngc_ros.evaluation.sequences import EvaluationSequences, cmu_sequences
from ngc_ros.model.runner import ModelRunner

pytestmark = pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
CONSTANT_STD = 1e-4
TARGET = 25
#: The gated Table III checkpoint (committed): it predicts every value, the constant
#: ones too (up to 0.018 off their training mean), so Li et al.'s replacement matters.
TABLE3_CHECKPOINT = REPO / 'models' / 'cmu_table3_gate_only.pt'


def _rotation(r: np.ndarray) -> np.ndarray:
    """Rodrigues' formula for one exp-map triple."""
    theta = np.linalg.norm(r)
    k = r / max(theta, np.finfo(np.float32).eps)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(theta) * cross + (1 - np.cos(theta)) * cross @ cross


def _euler(rotation: np.ndarray) -> np.ndarray:
    """The decomposition of the literature's evaluation code (incl. its gimbal-lock case)."""
    if abs(rotation[0, 2]) == 1:
        second = -np.sign(rotation[0, 2]) * np.pi / 2
        return np.array([np.arctan2(rotation[0, 1], rotation[0, 2]), second, 0.0])
    second = -np.arcsin(rotation[0, 2])
    cos = np.cos(second)
    return np.array([np.arctan2(rotation[1, 2] / cos, rotation[2, 2] / cos), second,
                     np.arctan2(rotation[0, 1] / cos, rotation[0, 0] / cos)])


def _euler_frames(frames: np.ndarray) -> np.ndarray:
    """(T, D) exp-map frames with every triple (the root position's too) as Euler angles."""
    out = frames.copy()
    for t in range(len(frames)):
        for k in range(0, frames.shape[1], 3):
            out[t, k:k + 3] = _euler(_rotation(frames[t, k:k + 3]))
    return out


def _li_error(observed: np.ndarray, predicted: np.ndarray, target: np.ndarray,
              mean: np.ndarray, ignored: np.ndarray) -> np.ndarray:
    """Li et al.'s per-frame error of one sequence, (25,)."""
    truth = np.concatenate([observed, target]).astype(np.float64)
    guess = predicted.astype(np.float64)
    truth[:, ignored], guess[:, ignored] = mean[ignored], mean[ignored]
    truth, guess = _euler_frames(truth), _euler_frames(guess)
    truth[:, :6], guess[:, :6] = 0.0, 0.0
    used = np.flatnonzero(truth.std(axis=0) > CONSTANT_STD)
    return np.sqrt(((truth[-TARGET:, used] - guess[:, used]) ** 2).sum(axis=1))


@pytest.fixture(scope='module')
def training_statistics() -> tuple[np.ndarray, np.ndarray]:
    """Mean and "constant" mask of every value over all stored training frames (their
    loader takes the statistics before it keeps every second frame)."""
    present, _ = cmu_li.available_actions(CMU_LI, 'train')
    frames = np.concatenate([cmu_li.read_recording(path) for action in present
                             for _, path in cmu_li.recording_paths(CMU_LI, 'train', action)])
    std = frames.std(axis=0)
    return frames.mean(axis=0), std < CONSTANT_STD


def _both_errors(predictor: MotionPredictor, seqs: EvaluationSequences, mean: np.ndarray,
                 ignored: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(ours, Li et al.'s) per-sequence, per-frame errors of one predictor, (8, 25) each."""
    predicted = np.asarray(predictor.predict(seqs.observed, TARGET))
    theirs = np.stack([_li_error(o, p, t, mean, ignored)
                       for o, p, t in zip(seqs.observed, predicted, seqs.target, strict=True)])
    return euler_angle_error(predicted, seqs.target), theirs


@pytest.mark.parametrize('action', ['basketball', 'jumping'])
def test_table3_actions_score_as_in_li_et_al(training_statistics, action):
    mean, ignored = training_statistics
    assert ignored.sum() == 47  # values that never move in training (DOF-less axes)
    seqs = cmu_sequences(cmu_li.load_cmu_li(CMU_LI, 'test', [action]), action, TARGET)
    for predictor in (ZeroVelocity(), ConstantVelocity()):
        ours, theirs = _both_errors(predictor, seqs, mean, ignored)
        np.testing.assert_allclose(ours, theirs, atol=1e-4)
        assert theirs.mean(axis=0)[-1] > 0.5  # moving motion: a real error, not zeros
    # A network's constant values are not exactly constant; the mean replacement then
    # moves the error by at most ~0.002 rad (measured: the held-out gated checkpoint;
    # 0.001 for its final fit, committed now), far below the table's 0.01.
    model = CheckpointPredictor(ModelRunner.from_checkpoint(TABLE3_CHECKPOINT), 'gated')
    ours, theirs = _both_errors(model, seqs, mean, ignored)
    np.testing.assert_allclose(ours.mean(axis=0), theirs.mean(axis=0), atol=5e-3)
