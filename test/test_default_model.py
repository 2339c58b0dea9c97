"""The embedded default model: small, self-describing, and better than the baselines."""
import json

import numpy as np
import pytest

from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.layouts import get_layout
from ngc_ros.model.checkpoint import read_checkpoint
from ngc_ros.model.runner import ModelRunner, default_model_path
from ngc_ros.training.data_sources import cmu_clips_data
from ngc_ros.training.heldout import compare_on_windows


@pytest.fixture(scope='module')
def runner():
    return ModelRunner.from_checkpoint(None)


def test_the_shipped_file_is_under_16_mb_and_describes_itself(runner):
    assert default_model_path().stat().st_size < 16 * 1024 * 1024
    meta = runner.meta
    assert meta.layout == 'ntu-25' and meta.joint_names == get_layout('ntu-25').joint_names
    assert (meta.tau, meta.horizon, meta.frame_period_s) == (10, 10, 0.04)
    assert meta.representation == 'positions' and meta.root_relative
    assert {'walk', 'jump', 'kick', 'hop'} <= set(meta.class_names)
    assert meta.training['command'].startswith('train ')
    assert 'CMU clips' in meta.training['data']
    _, same = read_checkpoint(default_model_path())
    assert json.loads(same.to_json()) == json.loads(meta.to_json())


def test_it_beats_zero_and_constant_velocity_at_every_horizon_on_held_out_real_frames(runner):
    data = cmu_clips_data(default_cmu_dir(), runner.meta.tau, runner.meta.horizon)
    results = compare_on_windows('NGC', runner.predict, data.val)
    ngc = results['NGC']
    assert len(ngc) == 10 and np.isfinite(ngc).all()
    assert np.all(ngc < results['zero-velocity']), results
    assert np.all(ngc < results['constant-velocity']), results
