"""The fused inference path gives the plain NGCNet forward's outputs, to float32 rounding."""
import numpy as np
import pytest
import torch
from model_helpers import chain_edges, make_meta, small_config

from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.crf import LinearChainCRF
from ngc_ros.model.fast_inference import CRFDecoder, FusedNGC, gcn_block_matrix
from ngc_ros.model.graph import GCNBlock, normalized_adjacency
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner

ATOL, RTOL = 2e-5, 1e-4


def trained_looking(model: NGCNet, seed: int) -> NGCNet:
    """Random batch-norm statistics and affine terms, as training leaves them (eval mode)."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for module in model.modules():
            if isinstance(module, torch.nn.BatchNorm1d):
                size = module.num_features
                module.running_mean.copy_(torch.randn(size, generator=generator))
                module.running_var.copy_(0.5 + torch.rand(size, generator=generator))
                module.weight.copy_(torch.randn(size, generator=generator))
                module.bias.copy_(torch.randn(size, generator=generator))
        crf = model.action_decoder.crf
        crf.transitions.copy_(torch.randn(crf.transitions.shape, generator=generator))
        crf.start.copy_(torch.randn(crf.start.shape, generator=generator))
        decoder = model.motion_decoder
        for extra in (decoder.skip, decoder.gate, decoder.gate_bias):
            if extra is not None:
                extra.copy_(0.3 * torch.randn(extra.shape, generator=generator))
    return model.eval()


CONFIGS = {
    'paper N25 tau10 H10': dict(num_joints=25, tau=10, horizon=10, lstm_layers=4,
                                edges=chain_edges(25)),
    'N32 tau50 H25': dict(num_joints=32, tau=50, horizon=25, num_classes=7,
                          edges=chain_edges(32)),
    'small': dict(),
    'unidirectional LSTM': dict(bidirectional=False),
    'without non-local attention': dict(nonlocal_attention=False),
    'displacement scale': dict(displacement_scale=0.05),
    'literal eq. 14 (no velocity residual)': dict(velocity_residual=False,
                                                  displacement_scale=0.2),
    'linear skip of the window': dict(linear_skip=True, displacement_scale=0.2),
    'baseline gate, with the skip': dict(baseline_gate=True, linear_skip=True),
    'baseline gate': dict(baseline_gate=True, displacement_scale=0.3),
    'baseline gate, with constant acceleration': dict(baseline_gate=True,
                                                      acceleration_expert=True),
    'baseline gate, skip and constant acceleration (the default model)': dict(
        baseline_gate=True, linear_skip=True, acceleration_expert=True),
    'full graph, unscaled attention': dict(adjacency='full', scaled_attention=False),
    'learnable graph, odd sizes': dict(adjacency='learnable', qk_gcn_dims=(5, 2),
                                       value_gcn_dims=(6, 3), tc_channels=7, action_kernel=5),
}


@pytest.mark.parametrize('name', CONFIGS)
def test_fused_forward_equals_the_plain_forward(name):
    torch.manual_seed(0)
    model = trained_looking(NGCNet(small_config(**CONFIGS[name])), seed=1)
    c = model.config
    fused = FusedNGC(model)
    for batch in (1, 3):
        observed = torch.randn(batch, c.tau, c.num_joints, 3)
        with torch.inference_mode():
            plain = model(observed)
            future, emissions = fused(observed)
        torch.testing.assert_close(future, plain.future, atol=ATOL, rtol=RTOL)
        torch.testing.assert_close(emissions, plain.emissions, atol=ATOL, rtol=RTOL)
    with torch.inference_mode():
        only_motion, none = fused(observed, recognise=False)
    assert none is None
    torch.testing.assert_close(only_motion, future)


def test_gcn_block_matrix_is_the_block_in_eval_mode():
    torch.manual_seed(2)
    adjacency = normalized_adjacency(6, chain_edges(6))
    block = GCNBlock(4, 3, 6, adjacency)
    with torch.no_grad():
        block.norm.running_mean.normal_()
        block.norm.running_var.uniform_(0.5, 2.0)
    block.eval()
    x = torch.randn(2, 5, 6, 4)
    weight, bias = gcn_block_matrix(block)
    with torch.no_grad():
        folded = torch.relu(x.reshape(10, 24) @ weight + bias).reshape(2, 5, 6, 3)
        torch.testing.assert_close(folded, block(x), atol=1e-6, rtol=1e-5)


def test_fusing_a_model_in_training_mode_is_refused():
    with pytest.raises(ValueError, match='eval'):
        FusedNGC(NGCNet(small_config()).train())


class _DriftedNGC(NGCNet):
    """A model whose forward changed in a way the fused path does not know about."""

    def forward(self, observed, *args, **kwargs):
        out = super().forward(observed, *args, **kwargs)
        out.future = out.future + 1e-2
        return out


def test_fusing_a_model_it_does_not_mirror_is_refused():
    with pytest.raises(ValueError, match='differs from the plain forward in future'):
        FusedNGC(_DriftedNGC(small_config()).eval())


def _torch_crf(crf: LinearChainCRF, emissions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The torch CRF's float32 Viterbi path and its marginals computed in float64."""
    e = torch.from_numpy(emissions)
    with torch.no_grad():
        path = crf.viterbi(e)[0].numpy()
        marginals = LinearChainCRF(crf.num_classes).double()
        marginals.load_state_dict(crf.state_dict())
        return path, marginals.last_frame_marginals(e.double()).numpy()


@pytest.mark.parametrize('batch, frames, classes, spread', [
    (1, 10, 4, 1.0), (5, 50, 60, 3.0), (3, 2, 2, 1.0), (2, 10, 5, 200.0)])
def test_crf_decoder_gives_the_same_path_and_marginals(batch, frames, classes, spread):
    rng = np.random.default_rng(frames + classes)
    crf = LinearChainCRF(classes)
    with torch.no_grad():
        crf.transitions.copy_(torch.from_numpy(rng.normal(size=(classes, classes))))
        crf.start.copy_(torch.from_numpy(rng.normal(size=classes)))
    decoder = CRFDecoder(crf)
    for _ in range(5):
        emissions = (spread * rng.normal(size=(batch, frames, classes))).astype(np.float32)
        path, marginals = decoder.decode(emissions)
        expected_path, expected_marginals = _torch_crf(crf, emissions)
        np.testing.assert_array_equal(path, expected_path)
        np.testing.assert_allclose(marginals, expected_marginals, atol=1e-12, rtol=1e-9)
        assert path.dtype == np.int64 and marginals.dtype == np.float64


def test_crf_decoder_breaks_ties_like_the_torch_crf():
    crf = LinearChainCRF(4)  # all-zero transitions: every path through equal emissions ties
    emissions = np.zeros((2, 6, 4), np.float32)
    emissions[1, :, 2:] = 1.0  # classes 2 and 3 tie on every frame
    path, _ = CRFDecoder(crf).decode(emissions)
    np.testing.assert_array_equal(path, _torch_crf(crf, emissions)[0])


def test_runner_fast_and_plain_paths_agree(tmp_path):
    torch.manual_seed(3)
    config = small_config(num_joints=7, tau=8, horizon=6, num_classes=4,
                          edges=chain_edges(7), displacement_scale=0.2, velocity_residual=True)
    path = save_checkpoint(tmp_path / 'm.pt', trained_looking(NGCNet(config), seed=4),
                           make_meta(config))
    fast, plain = ModelRunner.from_checkpoint(path), ModelRunner.from_checkpoint(path, fused=False)
    assert fast.fused is not None and plain.fused is None
    observed = np.random.default_rng(5).normal(size=(4, 8, 7, 3))
    a, b = fast.infer(observed), plain.infer(observed)
    np.testing.assert_allclose(a.future, b.future, atol=1e-5, rtol=1e-4)
    np.testing.assert_array_equal(a.label_path, b.label_path)
    np.testing.assert_allclose(a.scores, b.scores, atol=1e-6)
    np.testing.assert_allclose(fast.predict(observed[0]), plain.predict(observed[0]),
                               atol=1e-5, rtol=1e-4)
