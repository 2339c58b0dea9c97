"""The numpy LSTMs give torch's LSTM outputs, and one step is the LSTM cell's equations."""
import numpy as np
import pytest
import torch
from model_helpers import make_meta, small_config
from threadpoolctl import threadpool_info

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.numpy_lstm import CellBuffers, NumpyLSTM, cell_weights
from ngc_ros.model.runner import ModelRunner


@pytest.mark.parametrize('layers, bidirectional, hidden, inputs', [
    (4, True, 40, 15), (1, True, 7, 3), (3, False, 12, 5), (2, True, 200, 75)])
@pytest.mark.parametrize('batch, steps', [(1, 10), (5, 3), (2, 1)])
@pytest.mark.parametrize('library', ['numpy', 'torch'])
def test_numpy_lstm_equals_torch(layers, bidirectional, hidden, inputs, batch, steps, library):
    torch.manual_seed(layers * 100 + hidden)
    lstm = torch.nn.LSTM(inputs, hidden, num_layers=layers, batch_first=True,
                         bidirectional=bidirectional)
    with torch.no_grad():
        for weight in lstm.parameters():  # larger than the default init: saturating gates
            weight.mul_(4.0)
    x = torch.randn(batch, steps, inputs)
    with torch.inference_mode():
        want, _ = lstm(x)
    got = NumpyLSTM(lstm, library)(np.ascontiguousarray(x.numpy().transpose(1, 0, 2)))
    assert got.shape == (steps, batch, hidden * (2 if bidirectional else 1))
    np.testing.assert_allclose(got.transpose(1, 0, 2), want.numpy(), atol=3e-6, rtol=1e-5)


def test_one_step_is_the_lstm_cell_equations():
    rng = np.random.default_rng(3)
    hidden, inputs, batch = 6, 4, 3
    w_ih, w_hh = rng.normal(size=(4 * hidden, inputs)), rng.normal(size=(4 * hidden, hidden))
    b_ih, b_hh = rng.normal(size=4 * hidden), rng.normal(size=4 * hidden)
    x, h, c = (rng.normal(size=(batch, n)) for n in (inputs, hidden, hidden))
    # The equations, in float64, torch's (i, f, g, o) row order.
    z = x @ w_ih.T + h @ w_hh.T + b_ih + b_hh
    i, f, g, o = np.split(z, 4, axis=1)
    sigmoid = 1 / (1 + np.exp(-np.stack((i, f, o))))
    c_want = sigmoid[1] * c + sigmoid[0] * np.tanh(g)
    h_want = sigmoid[2] * np.tanh(c_want)

    in_w, rec_w, bias = cell_weights(*(torch.tensor(a, dtype=torch.float32)
                                       for a in (w_ih, w_hh, b_ih, b_hh)))
    buffers = CellBuffers((batch,), hidden)
    buffers.cell[:] = c
    np.copyto(buffers.gates, x @ in_w + h @ rec_w + bias)
    h_got = np.empty((batch, hidden), np.float32)
    buffers.update(h_got)
    np.testing.assert_allclose(buffers.cell, c_want, atol=1e-5)
    np.testing.assert_allclose(h_got, h_want, atol=1e-5)


def test_numpy_lstm_refuses_what_it_does_not_mirror():
    with pytest.raises(ValueError, match='biases'):
        NumpyLSTM(torch.nn.LSTM(3, 4, bias=False))
    with pytest.raises(ValueError, match='projection'):
        NumpyLSTM(torch.nn.LSTM(3, 4, batch_first=True, proj_size=2))


def _blas_threads() -> list[int]:
    return [pool['num_threads'] for pool in threadpool_info() if pool['user_api'] == 'blas']


def test_compute_threads_sets_both_pools_and_restores_them():
    before_torch, before_blas = torch.get_num_threads(), _blas_threads()
    target = 2 if before_torch == 1 else 1
    with compute_threads(target):
        assert torch.get_num_threads() == target and set(_blas_threads()) == {target}
    assert torch.get_num_threads() == before_torch and _blas_threads() == before_blas


@pytest.mark.parametrize('fast, expected', [(True, 1), (False, 2)])
def test_runner_threads_keep_torch_on_one_thread_on_the_fused_path(fast, expected):
    config = small_config()
    runner = ModelRunner(NGCNet(config), make_meta(config), fused=fast)
    runner.threads = 2
    with compute_threads(1):  # restores the session's counts afterwards
        runner.infer(np.zeros((config.tau, config.num_joints, 3)))
        assert torch.get_num_threads() == expected
