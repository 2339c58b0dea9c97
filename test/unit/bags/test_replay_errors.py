"""Scoring predictions against the bag's own later frames, and the summary built on it."""

from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.bags.prediction_error import PredictionErrors
from ngc_ros.bags.replay_summary import ReplaySummary
from ngc_ros.core.predictor_core import Prediction

DT_NS = 40_000_000
HORIZON = 3


def _position(stamp_ns: int) -> np.ndarray:
    """Two joints moving along x at 1 m/s: the truth at any instant."""
    x = stamp_ns / 1e9
    return np.array([[x, 0.0, 1.0], [x, 0.5, 1.0]])


def _prediction(stamp_ns: int, offset_m: float = 0.1, body_id: int = 0) -> Prediction:
    """A prediction that is `offset_m` off the truth along z at every step."""
    future_stamps = stamp_ns + DT_NS * np.arange(1, HORIZON + 1)
    future = np.stack([_position(s) + [0.0, 0.0, offset_m] for s in future_stamps])
    return Prediction(body_id=body_id, stamp_ns=stamp_ns, frame_id='world', dt_s=DT_NS / 1e9,
                      joint_names=('a', 'b'), observed=_position(stamp_ns)[None],
                      future=future, future_stamps_ns=future_stamps,
                      label_path=np.zeros(1, int), label='walk', class_names=('walk',),
                      scores=np.ones(1), filtered_scores=np.ones(1))


def test_constant_offset_is_measured_at_every_scorable_step():
    errors = PredictionErrors(HORIZON, max_gap_s=0.5)
    # Frames every 30 ms: truth between them is interpolated (exactly, for linear motion).
    for stamp in range(10**9, 2 * 10**9, 30_000_000):
        errors.add(_prediction(stamp))
    mean, count = errors.mean_error_m()
    np.testing.assert_allclose(mean, 0.1, atol=1e-9)
    # Near the end the future lies beyond the last frame: fewer scored at longer horizons.
    assert count[0] > count[1] > count[2] > 0


def test_no_score_across_a_gap_or_for_another_body():
    errors = PredictionErrors(HORIZON, max_gap_s=0.05)
    errors.add(_prediction(10**9))
    errors.add(_prediction(10**9 + 10**8))  # 100 ms later: a new stretch
    errors.add(_prediction(10**9 + 2 * DT_NS, body_id=1))  # truth of another body only
    mean, count = errors.mean_error_m()
    assert count.sum() == 0 and np.isnan(mean).all()


def test_agreement_with_ground_truth_in_force_at_each_tick():
    summary = ReplaySummary(horizon_s=np.array([0.04]), class_names=('walk', 'hop'),
                            layout='ntu-25')
    summary.note_truth(100, 'walk')
    summary.note_truth(300, 'hop')
    for stamp, label in ((150, 'walk'), (250, 'hop'), (300, 'hop'), (400, 'walk')):
        summary.note_prediction(stamp, 0, label)
    assert summary.agreement() == pytest.approx(0.5)
    assert summary.timeline[0] == [(150, 'walk'), (250, 'hop'), (400, 'walk')]


def test_agreement_needs_a_shared_vocabulary():
    summary = ReplaySummary(horizon_s=np.array([0.04]), class_names=('c0', 'c1'),
                            layout='ntu-25')
    summary.note_truth(100, 'walk')
    summary.note_prediction(150, 0, 'c0')
    assert summary.agreement() is None
