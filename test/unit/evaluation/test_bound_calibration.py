"""The bounds' offline multipliers: the split-conformal level on known samples and on
streams, of scores scaled by a line fitted on other streams."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ngc_ros.core.online_bounds import spread_scale
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.cmu_clips import default_cmu_dir, load_clip
from ngc_ros.evaluation import held_out_streams
from ngc_ros.evaluation.bound_calibration import (
    LEVELS,
    calibrate_bounds,
    conformal_radius,
    fit_spread,
    held_out_errors,
)
from ngc_ros.evaluation.held_out_streams import stream_held_out
from ngc_ros.model.runner import ModelRunner

CLIP = default_cmu_dir() / '131_01.bvh'
needs_clip = pytest.mark.skipif(not CLIP.is_file(), reason='CMU clip 131_01.bvh not present')


@pytest.mark.parametrize(('n', 'coverage', 'rank'), [(19, 0.9, 18), (9, 0.9, 9),
                                                      (99, 0.5, 50), (1000, 0.99, 991)])
def test_the_radius_is_the_ceil_n_plus_one_coverage_th_smallest(n, coverage, rank):
    scores = np.random.default_rng(n).permutation(np.arange(1, n + 1, dtype=float))
    assert conformal_radius(scores, coverage) == rank
    columns = np.stack([scores, 2 * scores], axis=1)       # per column, along axis 0
    np.testing.assert_array_equal(conformal_radius(columns, coverage), [rank, 2 * rank])


def test_too_few_scores_for_the_level_are_refused():
    with pytest.raises(ValueError, match='no finite radius'):
        conformal_radius(np.arange(8.0), 0.9)       # ceil(9 * 0.9) = 9 > 8


def test_a_new_exchangeable_score_is_covered_with_the_stated_probability():
    """P(new <= radius) = ceil((n + 1) c) / (n + 1) >= c for continuous exchangeable scores."""
    rng = np.random.default_rng(7)
    n, coverage, trials = 20, 0.9, 40_000
    draws = rng.exponential(size=(trials, n + 1))
    radii = conformal_radius(draws[:, :n].T, coverage)
    covered = (draws[:, n] <= radii).mean()
    exact = math.ceil((n + 1) * coverage) / (n + 1)
    assert exact >= coverage
    assert covered == pytest.approx(exact, abs=4 * math.sqrt(exact * (1 - exact) / trials))


def test_the_spread_is_the_least_squares_line_of_the_errors_on_the_speed():
    rng = np.random.default_rng(3)
    speeds = rng.uniform(0.0, 2.0, (500, 4))
    ok = rng.random((500, 2)) < 0.8
    errors = np.stack([0.01 + 0.05 * speeds, 0.03 + 0.0 * speeds], axis=1)   # exact lines
    errors[:, 1] += rng.normal(0.0, 0.001, (500, 4))
    (a0, b0), (a1, b1) = fit_spread(errors, speeds, ok)
    assert (a0, b0) == pytest.approx((0.01, 0.05), abs=1e-6)
    assert a1 == pytest.approx(0.03, abs=3e-4) and abs(b1) < 3e-4
    falling = np.stack([0.2 - 0.05 * speeds] * 2, axis=1)     # faster, smaller: no slope
    for a, b in fit_spread(falling, speeds, np.ones((500, 2), dtype=bool)):
        assert b == 0.0 and a == pytest.approx(falling.mean(), abs=1e-6)
    tiny = fit_spread(np.zeros((500, 2, 4)), speeds, ok)      # a scale never reaches 0
    assert all(a > 0 for a, _ in tiny)


@needs_clip
def test_calibrated_multipliers_are_the_level_of_each_steps_scaled_held_out_errors(
        ntu_model, monkeypatch):
    monkeypatch.setattr(held_out_streams, 'SECONDS_PER_CLIP', 6.0)
    runner = ModelRunner.from_checkpoint(ntu_model)
    motion = load_clip(CLIP, target_layout='ntu-25')
    clips = [LabelledClip(motion.positions[start:], np.zeros(len(motion.positions) - start,
                                                             dtype=int), motion.fps, 'walk')
             for start in (0, 30, 60, 90)]
    streams = stream_held_out(runner, clips)
    calibration = calibrate_bounds(streams)
    parts = [held_out_errors(s) for s in streams]
    fitted = [np.concatenate(p) for p in zip(*parts[0::2], strict=True)]
    assert calibration.spread == fit_spread(*fitted)          # the line: even streams
    errors, speeds, scored = (np.concatenate(p) for p in zip(*parts[1::2], strict=True))
    scores = errors / spread_scale(speeds, calibration.spread)  # the quantiles: odd ones
    horizon, joints = runner.meta.horizon, runner.meta.config.num_joints
    assert calibration.radii.shape == (len(LEVELS), horizon, joints)
    assert calibration.scored.tolist() == scored.sum(axis=0).tolist()
    for level, radii in zip(LEVELS, calibration.radii, strict=True):
        for step in range(horizon):
            sample = scores[scored[:, step], step]           # (n, N)
            rank = math.ceil((len(sample) + 1) * level)
            assert ((sample <= radii[step]).sum(axis=0) >= rank).all()
            assert ((sample < radii[step]).sum(axis=0) < rank).all()
    levels, stored = calibration.as_meta()
    assert levels == LEVELS and np.all(np.asarray(stored) >= calibration.radii)
    assert np.all(np.asarray(stored) - calibration.radii < 1.01e-6)


def test_one_stream_cannot_both_fit_the_scale_and_give_the_quantiles():
    with pytest.raises(ValueError, match='two'):
        calibrate_bounds([])
