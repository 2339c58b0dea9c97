"""The device path: names checked without torch, a missing GPU refused in one line at every
entry (runner, node parameters, replay, evaluate, bench), and, where torch sees a GPU, the
network there equal to the CPU's within float tolerance."""
import dataclasses

import numpy as np
import pytest
import torch
from bag_helpers import CMU_LI, REPO
from model_helpers import make_meta, small_config

from ngc_ros.bags.offline_replay import load_parameters
from ngc_ros.cli import bench, evaluate
from ngc_ros.cli.replay import build_parser
from ngc_ros.model.device_names import device_name, is_device_name
from ngc_ros.model.devices import DeviceUnavailable, inference_device, resolve_device
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError
from ngc_ros.pipeline.tick import build_core

HAS_GPU = torch.cuda.is_available()
needs_gpu = pytest.mark.skipif(not HAS_GPU, reason='torch sees no CUDA GPU (untested here)')
without_gpu = pytest.mark.skipif(HAS_GPU, reason='a GPU is there: nothing to refuse')


@pytest.mark.parametrize('name', ['cpu', 'cuda', 'cuda:0', 'cuda:12', 'auto'])
def test_device_names_are_accepted(name):
    assert is_device_name(name)
    assert device_name(name) == name
    assert PredictorParameters(device=name).problems() == []


@pytest.mark.parametrize('name', ['gpu', 'CPU', 'cuda:', 'cuda:x', 'cuda0', '', 'mps'])
def test_other_names_are_refused_before_torch_is_asked(name):
    assert not is_device_name(name)
    (problem,) = PredictorParameters(device=name).problems()
    assert problem.startswith('device must be')
    with pytest.raises(SystemExit):
        build_parser().parse_args(['bag', '--output', 'out', '--device', name])
    with pytest.raises(ValueError, match='device must be'):
        inference_device(name)


def test_auto_is_a_gpu_exactly_when_torch_sees_one():
    assert resolve_device('auto') == ('cuda' if HAS_GPU else 'cpu')
    assert inference_device('auto').type == ('cuda' if HAS_GPU else 'cpu')
    assert inference_device('cpu') == torch.device('cpu')


@without_gpu
@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_a_missing_gpu_is_refused_in_one_line_everywhere(capsys):
    with pytest.raises(DeviceUnavailable, match='sees no CUDA GPU'):
        inference_device('cuda')
    config = small_config()
    with pytest.raises(DeviceUnavailable, match='use device cpu'):
        ModelRunner(NGCNet(config), make_meta(config), device='cuda:0')
    with pytest.raises(StartupError, match="device 'cuda'.*sees no CUDA GPU"):
        build_core(dataclasses.replace(load_parameters(), device='cuda'))
    capsys.readouterr()
    assert evaluate.main(['--dataset', 'cmu-li', '--data-dir', str(CMU_LI), '--model',
                          str(REPO / 'models' / 'cmu_table3_gate_only.pt'),
                          '--device', 'cuda']) == 2
    assert 'sees no CUDA GPU' in capsys.readouterr().err
    assert bench.main(['--sections', 'training', '--device', 'cuda']) == 2
    assert 'sees no CUDA GPU' in capsys.readouterr().err


def test_on_the_cpu_nothing_changes():
    """device 'cpu' (the default) is the fused path it always was, the same outputs."""
    runner = ModelRunner.from_checkpoint()
    explicit = ModelRunner.from_checkpoint(device='cpu')
    assert runner.device == explicit.device == torch.device('cpu')
    assert explicit.fused is not None
    c = runner.meta.config
    windows = np.random.default_rng(1).normal(scale=0.3, size=(3, c.tau, c.num_joints, 3))
    np.testing.assert_array_equal(runner.infer(windows).future, explicit.infer(windows).future)


@needs_gpu
def test_the_gpu_network_equals_the_cpu_one_within_float_tolerance():
    cpu = ModelRunner.from_checkpoint()
    gpu = ModelRunner.from_checkpoint(device='cuda')
    assert gpu.fused is None and next(gpu.model.parameters()).is_cuda
    c = cpu.meta.config
    windows = np.random.default_rng(2).normal(scale=0.3, size=(33, c.tau, c.num_joints, 3))
    on_cpu, on_gpu = cpu.infer(windows), gpu.infer(windows)
    np.testing.assert_allclose(on_gpu.future, on_cpu.future, atol=1e-4)
    np.testing.assert_allclose(on_gpu.scores, on_cpu.scores, atol=1e-4)
    assert (on_gpu.label_path == on_cpu.label_path).mean() > 0.99


@needs_gpu
def test_the_gpu_refuses_the_cpu_only_paths():
    config = small_config()
    with pytest.raises(ValueError, match='CPU only'):
        ModelRunner(NGCNet(config), make_meta(config), fused=True, device='cuda')
