"""The embedded default model on CMU: small, self-describing, better than standing still.

It is scored on motion none of its training saw: the CMU test files of Li et al.
and the real CMU clips beside the repository, clean and as a noisy 30 Hz tracker
delivers them, slowed down, and a person standing still (the goals of the earlier
CMU-only default models; its goals on people are in test_default_model_people.py).
"""
import json

import numpy as np
import pytest
from bag_helpers import CMU_LI

from ngc_ros.data import taxonomy
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.layouts import get_layout
from ngc_ros.evaluation.tracker_benchmark import evaluate_conditions, unseen_sources
from ngc_ros.model.checkpoint import read_checkpoint
from ngc_ros.model.runner import ModelRunner, default_model_path


@pytest.fixture(scope='module')
def runner():
    return ModelRunner.from_checkpoint(None)


@pytest.fixture(scope='module')
def results(runner):
    sources = unseen_sources(CMU_LI, default_cmu_dir(), tuple(runner.meta.class_names))
    return evaluate_conditions(runner, sources)


def test_the_shipped_file_is_under_16_mb_and_describes_itself(runner):
    assert default_model_path().stat().st_size < 16 * 1024 * 1024
    meta = runner.meta
    assert meta.layout == 'ntu-25' and meta.joint_names == get_layout('ntu-25').joint_names
    assert (meta.tau, meta.horizon, meta.frame_period_s) == (10, 10, 0.04)
    assert meta.representation == 'positions' and meta.root_relative
    assert meta.class_names == taxonomy.CLASSES and meta.taxonomy == dict(taxonomy.TAXONOMY)
    assert 0.0 < meta.unknown_below < 1.0 and 'unknown_calibration' in meta.training
    assert 0.9 in meta.bound_levels and 'bound_calibration' in meta.training
    radii = np.asarray(meta.bound_radii)
    assert radii.shape == (len(meta.bound_levels), meta.horizon, len(meta.joint_names))
    assert (np.diff(radii, axis=0) >= 0).all()    # quantiles of one sample, by level
    assert meta.training['command'].startswith('train ')
    assert 'Human3.6M subjects (1, 6, 7, 8, 9)' in meta.training['data']
    assert 'CMU (Li et al.) train split' in meta.training['data']
    _, same = read_checkpoint(default_model_path())
    assert json.loads(same.to_json()) == json.loads(meta.to_json())


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
@pytest.mark.parametrize('condition', ['clean', 'tracker', 'slow', 'slow+tracker'])
def test_it_beats_standing_still_on_unseen_moving_motion(results, condition):
    chosen = [r for r in results if r.condition == condition]
    assert {r.source for r in chosen} == {'CMU test files', 'real CMU clips'}
    for result in chosen:
        ngc = result.errors['NGC']
        assert len(ngc) == 10 and np.isfinite(ngc).all()
        assert np.all(ngc < result.errors['zero-velocity']), result


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
@pytest.mark.parametrize('condition', ['tracker', 'slow+tracker'])
def test_it_beats_constant_velocity_on_a_tracker_stream(results, condition):
    for result in (r for r in results if r.condition == condition):
        assert np.all(result.errors['NGC'] < result.errors['constant-velocity']), result


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_a_person_standing_still_is_predicted_better_than_by_standing_still(results):
    """Still input: below zero velocity (the tracker's noise itself) at every horizon, and
    flat (the earlier default models drifted: 1-4 mm and 15-190 mm above zero velocity)."""
    for result in (r for r in results if r.condition == 'still'):
        ngc, zero = result.errors['NGC'], result.errors['zero-velocity']
        assert np.all(ngc < zero), result
        assert ngc[-1] - ngc[0] < 0.003, result


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_on_clean_mocap_it_beats_constant_velocity_at_every_horizon(results):
    """40 ms included: constant velocity's best horizon, where the mixture's constant
    acceleration (damped by the gate) is what gets ahead of it."""
    for result in (r for r in results if r.condition == 'clean'):
        assert np.all(result.errors['NGC'] < result.errors['constant-velocity']), result
