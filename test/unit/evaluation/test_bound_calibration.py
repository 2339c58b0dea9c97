"""The bounds' offline radii: the split-conformal level on known samples and on streams."""
from __future__ import annotations

import math

import numpy as np
import pytest

from ngc_ros.data.cmu_clips import default_cmu_dir, load_clip
from ngc_ros.evaluation import held_out_streams
from ngc_ros.evaluation.bound_calibration import (
    LEVELS,
    calibrate_bounds,
    conformal_radius,
    held_out_errors,
)
from ngc_ros.evaluation.held_out_streams import stream_held_out
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.clip_windows import LabelledClip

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


@needs_clip
def test_calibrated_radii_are_the_level_of_each_steps_held_out_errors(ntu_model, monkeypatch):
    monkeypatch.setattr(held_out_streams, 'SECONDS_PER_CLIP', 4.0)
    runner = ModelRunner.from_checkpoint(ntu_model)
    motion = load_clip(CLIP, target_layout='ntu-25')
    clips = [LabelledClip(motion.positions, np.zeros(len(motion.positions), dtype=int),
                          motion.fps, 'walk')] * 2
    streams = stream_held_out(runner, clips)
    calibration = calibrate_bounds(streams)
    errors = np.concatenate([held_out_errors(s)[0] for s in streams])
    scored = np.concatenate([held_out_errors(s)[1] for s in streams])
    horizon, joints = runner.meta.horizon, runner.meta.config.num_joints
    assert calibration.radii.shape == (len(LEVELS), horizon, joints)
    assert calibration.scored.tolist() == scored.sum(axis=0).tolist()
    for level, radii in zip(LEVELS, calibration.radii, strict=True):
        for step in range(horizon):
            sample = errors[scored[:, step], step]           # (n, N)
            rank = math.ceil((len(sample) + 1) * level)
            assert ((sample <= radii[step]).sum(axis=0) >= rank).all()
            assert ((sample < radii[step]).sum(axis=0) < rank).all()
    levels, stored = calibration.as_meta()
    assert levels == LEVELS and np.all(np.asarray(stored) >= calibration.radii)
    assert np.all(np.asarray(stored) - calibration.radii < 1.01e-6)
