"""The residual GRU seq2seq baseline: roll-out, safe files, reproducible cached training."""
import numpy as np
import pytest
import torch

from ngc_ros.data.windows import WindowSet
from ngc_ros.evaluation.heldout import per_horizon_error
from ngc_ros.model.seq2seq_baseline import (
    ResidualSeq2Seq,
    Seq2SeqMeta,
    Seq2SeqPredictor,
    load_seq2seq,
    save_seq2seq,
)
from ngc_ros.training.baseline_training import BaselineSettings, cached_seq2seq, train_seq2seq

SMALL = BaselineSettings(steps=600, batch_size=32, learning_rate=3e-3, hidden=64, threads=1)


def linear_motion(count: int, seed: int, tau: int = 6, horizon: int = 4,
                  joints: int = 3) -> WindowSet:
    """Windows of joints moving at a constant velocity each (metres, 25 fps)."""
    rng = np.random.default_rng(seed)
    start = rng.normal(scale=0.5, size=(count, 1, joints, 3))
    velocity = rng.normal(scale=0.03, size=(count, 1, joints, 3))
    frames = start + velocity * np.arange(tau + horizon)[None, :, None, None]
    return WindowSet(frames[:, :tau], frames[:, tau:], np.zeros((count, tau), np.int64))


def test_untrained_model_predicts_zero_velocity_in_metres():
    torch.manual_seed(0)
    meta = Seq2SeqMeta(pose_size=9, tau=6, horizon=4, hidden=16, residual_scale=0.1,
                       norm_mean=(0.1, -0.2, 1.0), norm_std=(0.5, 0.5, 0.25))
    observed = linear_motion(5, seed=1).observed
    future = Seq2SeqPredictor(ResidualSeq2Seq(meta)).predict(observed)
    assert future.shape == (5, 4, 3, 3) and future.dtype == np.float64
    np.testing.assert_allclose(future, np.repeat(observed[:, -1:], 4, axis=1), atol=1e-6)


def test_saved_model_loads_with_the_same_outputs(tmp_path):
    torch.manual_seed(1)
    model = ResidualSeq2Seq(Seq2SeqMeta(pose_size=9, tau=6, horizon=4, hidden=16,
                                        training={'steps': 3}))
    with torch.no_grad():
        model.residual.weight.normal_()
    loaded = load_seq2seq(save_seq2seq(tmp_path / 'gru.pt', model))
    assert loaded.meta == model.meta
    x = torch.randn(2, 6, 9)
    with torch.no_grad():
        torch.testing.assert_close(loaded(x), model(x))


def test_loading_refuses_other_files(tiny_checkpoint):
    with pytest.raises(ValueError, match='not a ngc_ros.seq2seq'):
        load_seq2seq(tiny_checkpoint)


def test_training_learns_the_motion_and_is_reproducible():
    train, held_out = linear_motion(4096, seed=2), linear_motion(64, seed=3)
    first = train_seq2seq(train, SMALL, 'linear motion')
    second = train_seq2seq(train, SMALL, 'linear motion')
    for a, b in zip(first.state_dict().values(), second.state_dict().values(), strict=True):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    error = per_horizon_error(Seq2SeqPredictor(first).predict(held_out.observed),
                              held_out.future)
    zero_velocity = per_horizon_error(np.repeat(held_out.observed[:, -1:], 4, axis=1),
                                      held_out.future)
    assert np.all(error < 0.7 * zero_velocity)
    assert first.meta.training['steps'] == SMALL.steps
    assert first.meta.training['data'] == 'linear motion'


def test_cache_trains_once_per_settings_and_data(tmp_path):
    train = linear_motion(64, seed=4)
    settings = BaselineSettings(steps=2, batch_size=16, hidden=8, threads=1)
    model, cached = cached_seq2seq(tmp_path, train, settings, 'linear motion')
    again, cached_again = cached_seq2seq(tmp_path, train, settings, 'linear motion')
    assert (cached, cached_again) == (False, True)
    x = torch.randn(1, 6, 9)
    with torch.no_grad():
        torch.testing.assert_close(again(x), model(x))
    _, other = cached_seq2seq(tmp_path, train, BaselineSettings(steps=3, batch_size=16,
                                                                hidden=8, threads=1), 'x')
    assert other is False and len(list(tmp_path.glob('*.pt'))) == 2
