"""The network on ONNX Runtime gives the torch network's outputs, from the same graph bytes
every time, and refuses what it cannot run in one line naming the file."""
import numpy as np
import onnx
import pytest
import torch
from bag_helpers import CMU_LI, REPO
from model_helpers import assert_gpu_matches_the_cpu, chain_edges, make_meta, small_config

from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.model.checkpoint import CheckpointError, load_model, save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_graph import GraphError, export_graph
from ngc_ros.model.onnx_session import OnnxNetwork, cuda_provider_available
from ngc_ros.model.runner import ModelRunner, default_model_path
from ngc_ros.training.data_sources import cmu_clips_data, cmu_li_data

#: The issue's bounds: future within 1e-5 m (scaled by the outputs' size where a random
#: model's are larger than a metre), emissions within 1e-4.
FUTURE_ATOL, EMISSIONS_ATOL = 1e-5, 1e-4
SHIPPED = {'default model': default_model_path(),
           'CMU Table III, NGC': REPO / 'models' / 'cmu_table3_ngc.pt',
           'CMU Table III, gate only': REPO / 'models' / 'cmu_table3_gate_only.pt'}
#: Every model option of NGCConfig that changes the forward, one config each (the
#: shipped checkpoints use the bidirectional, attention, gate, skip, acceleration and
#: displacement-scale ones; the others are the ablations train offers).
CONFIGS = {
    'paper N25 tau10 H10': dict(num_joints=25, tau=10, horizon=10, lstm_layers=4,
                                edges=chain_edges(25)),
    'N32 tau50 H25': dict(num_joints=32, tau=50, horizon=25, num_classes=7,
                          edges=chain_edges(32)),
    'unidirectional LSTM': dict(bidirectional=False),
    'without non-local attention': dict(nonlocal_attention=False),
    'displacement scale': dict(displacement_scale=0.2),
    'linear skip of the window': dict(linear_skip=True, displacement_scale=0.2),
    'baseline gate': dict(baseline_gate=True, displacement_scale=0.3),
    'baseline gate, skip and constant acceleration (the default model)': dict(
        baseline_gate=True, linear_skip=True, acceleration_expert=True),
    'full graph': dict(adjacency='full'),
    'learnable graph, odd sizes': dict(adjacency='learnable', qk_gcn_dims=(5, 2),
                                       value_gcn_dims=(6, 3), tc_channels=7, action_kernel=5),
}


def trained_looking(model: NGCNet, seed: int) -> NGCNet:
    """Random batch-norm statistics, CRF potentials and decoder extras, as training
    leaves them (zeros and ones would hide a misplaced term), in eval mode."""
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


def torch_emissions(runner: ModelRunner, windows: np.ndarray) -> np.ndarray:
    """The torch network's emissions for ``windows`` in the caller's units."""
    meta = runner.meta
    shape = (-1, 3) if len(meta.norm_mean) == meta.config.pose_size else (3,)
    mean = torch.tensor(meta.norm_mean, dtype=torch.float32).reshape(shape)
    std = torch.tensor(meta.norm_std, dtype=torch.float32).reshape(shape)
    with torch.inference_mode():
        x = (torch.from_numpy(windows.astype(np.float32)) - mean) / std
        return runner.model(x).emissions.numpy()


def assert_same_outputs(onnx_runner: ModelRunner, torch_runner: ModelRunner,
                        windows: np.ndarray) -> None:
    """Future, emissions, Viterbi paths and newest-frame scores of the two engines agree."""
    ours, theirs = onnx_runner.infer(windows), torch_runner.infer(windows)
    scale = max(1.0, float(np.abs(theirs.future).max()))
    np.testing.assert_allclose(ours.future, theirs.future, rtol=0, atol=FUTURE_ATOL * scale)
    emissions = onnx_runner.network(windows.astype(np.float32)).emissions
    np.testing.assert_allclose(emissions, torch_emissions(torch_runner, windows), rtol=0,
                               atol=EMISSIONS_ATOL * max(1.0, float(np.abs(emissions).max())))
    assert np.array_equal(ours.label_path, theirs.label_path)
    np.testing.assert_allclose(ours.scores, theirs.scores, rtol=0, atol=1e-4)


def engines(model: NGCNet, meta) -> tuple[ModelRunner, ModelRunner]:
    return ModelRunner(model, meta, 'onnx', threads=1), ModelRunner(model, meta, 'torch')


@pytest.mark.parametrize('name', CONFIGS)
def test_onnx_equals_torch_for_every_model_option(name):
    torch.manual_seed(0)
    config = small_config(**CONFIGS[name])
    model = trained_looking(NGCNet(config), seed=1)
    onnx_runner, torch_runner = engines(model, make_meta(config))
    rng = np.random.default_rng(0)
    for batch in (1, 3):  # the graph's batch axis is dynamic
        windows = rng.normal(scale=0.3, size=(batch, config.tau, config.num_joints, 3))
        assert_same_outputs(onnx_runner, torch_runner, windows)
    only_motion = onnx_runner.infer(windows, recognise=False)
    assert only_motion.label_path.shape == (3, 0)
    np.testing.assert_array_equal(only_motion.future, onnx_runner.infer(windows).future)


@pytest.mark.parametrize('name', SHIPPED)
def test_onnx_equals_torch_on_each_shipped_checkpoint_random_windows(name):
    model, meta = load_model(SHIPPED[name])
    onnx_runner, torch_runner = engines(model, meta)
    c = meta.config
    shape = (-1, 3) if len(meta.norm_mean) == c.pose_size else (3,)
    mean, std = (np.reshape(v, shape) for v in (meta.norm_mean, meta.norm_std))
    noise = np.random.default_rng(3).normal(size=(16, c.tau, c.num_joints, 3))
    assert_same_outputs(onnx_runner, torch_runner, mean + std * noise)


@pytest.mark.skipif(not default_cmu_dir().exists(), reason='CMU clips not present')
def test_onnx_equals_torch_on_real_windows_default_model():
    model, meta = load_model(default_model_path())
    val = cmu_clips_data(default_cmu_dir(), meta.tau, meta.horizon, meta.frame_period_s).val
    onnx_runner, torch_runner = engines(model, meta)
    for start in range(0, len(val.observed), 64):
        assert_same_outputs(onnx_runner, torch_runner, val.observed[start:start + 64])


@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
@pytest.mark.parametrize('name', ['CMU Table III, NGC', 'CMU Table III, gate only'])
def test_onnx_equals_torch_on_real_windows_table3_models(name):
    model, meta = load_model(SHIPPED[name])
    val = cmu_li_data(CMU_LI, meta.tau, meta.horizon, actions=('basketball', 'jumping')).val
    onnx_runner, torch_runner = engines(model, meta)
    assert_same_outputs(onnx_runner, torch_runner, val.observed[:64])


def test_the_same_checkpoint_gives_the_same_graph_bytes_and_outputs():
    model, meta = load_model(default_model_path())
    first = export_graph(model, meta.norm_mean, meta.norm_std)
    again_model, _ = load_model(default_model_path())
    assert export_graph(again_model, meta.norm_mean, meta.norm_std) == first
    lstm_nodes = [n for n in onnx.load_from_string(first).graph.node if n.op_type == 'LSTM']
    assert len(lstm_nodes) == meta.config.lstm_layers  # one ONNX LSTM node per layer
    windows = np.random.default_rng(1).normal(scale=0.3, size=(
        5, meta.tau, meta.config.num_joints, 3)).astype(np.float32)
    a, b = OnnxNetwork(first, threads=1)(windows), OnnxNetwork(first, threads=1)(windows)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_the_session_takes_the_node_thread_settings():
    runner = ModelRunner.from_checkpoint(threads=2)
    assert runner.engine == 'onnx' and runner.network.threads == 2
    options = runner.network.session.get_session_options()
    assert (options.intra_op_num_threads, options.inter_op_num_threads) == (2, 1)
    assert runner.network.providers == ['CPUExecutionProvider']
    with pytest.raises(ValueError, match='threads must be >= 0'):
        OnnxNetwork(runner.network.graph, threads=-1)


def test_a_graph_onnx_runtime_cannot_load_is_refused_in_one_line(tmp_path):
    config = small_config()
    model = NGCNet(config).eval()
    graph = export_graph(model, (0.0,) * 3, (1.0,) * 3)
    with pytest.raises(GraphError) as refused:
        OnnxNetwork(graph[:len(graph) // 2])
    assert '\n' not in str(refused.value) and 'ONNX Runtime cannot load' in str(refused.value)


def test_a_checkpoint_whose_graph_cannot_be_run_is_refused_naming_the_file(tmp_path,
                                                                           monkeypatch):
    """The exporter's output is cut in half (as a graph ONNX Runtime cannot parse): the
    loading error names the checkpoint, in one line."""
    config = small_config()
    path = save_checkpoint(tmp_path / 'model.pt', NGCNet(config), make_meta(config))
    import ngc_ros.model.runner as runner_module
    real_export = runner_module.export_graph
    monkeypatch.setattr(runner_module, 'export_graph',
                        lambda *args: real_export(*args)[:1000])
    with pytest.raises(CheckpointError) as refused:
        ModelRunner.from_checkpoint(path)
    message = str(refused.value)
    assert '\n' not in message and str(path) in message and 'ONNX Runtime' in message


def test_the_torch_engine_stays_for_a_model_that_trains():
    config = small_config()
    model = NGCNet(config)
    runner = ModelRunner(model, make_meta(config))
    assert runner.engine == 'torch' and runner.network is None
    with pytest.raises(ValueError, match='engine must be one of onnx, torch'):
        ModelRunner(model, make_meta(config), engine='numpy')


@pytest.mark.skipif(not (torch.cuda.is_available() and cuda_provider_available()),
                    reason='needs a CUDA GPU and onnxruntime-gpu (none here: the CUDA '
                           'provider is untested on this machine)')
def test_the_cuda_provider_equals_the_cpu_session():
    gpu = ModelRunner.from_checkpoint(device='cuda')
    assert gpu.engine == 'onnx' and gpu.network.providers[0] == 'CUDAExecutionProvider'
    assert_gpu_matches_the_cpu(gpu)
