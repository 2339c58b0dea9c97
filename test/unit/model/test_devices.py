"""The device path: names checked before torch is asked, a missing GPU refused in one line
at every entry (runner, node start-up, replay, evaluate, bench, train), and, where torch
sees a GPU, the torch network there equal to the CPU's within float tolerance (ONNX
Runtime's CUDA provider: test_onnx_runner.py)."""
import dataclasses

import pytest
import torch
from bag_helpers import CMU_LI, REPO
from model_helpers import assert_gpu_matches_the_cpu, make_meta, small_config

from ngc_ros.bags import offline_replay
from ngc_ros.bags.errors import ConfigurationError
from ngc_ros.bags.offline_replay import load_parameters
from ngc_ros.bench.replay_throughput import ReplayResult
from ngc_ros.bench.report import replay_rows, training_rows
from ngc_ros.bench.roofline import Floor
from ngc_ros.bench.training_throughput import TrainingResult
from ngc_ros.cli import bench, evaluate, train
from ngc_ros.cli.replay import build_parser
from ngc_ros.model.device_names import device_name, is_device_name
from ngc_ros.model.devices import DeviceUnavailable, inference_device, resolve_device
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_session import cuda_provider_available
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError
from ngc_ros.pipeline.tick import build_core

HAS_GPU = torch.cuda.is_available()
needs_gpu = pytest.mark.skipif(not HAS_GPU, reason='torch sees no CUDA GPU (untested here)')
without_gpu = pytest.mark.skipif(HAS_GPU, reason='a GPU is there: nothing to refuse')


@pytest.mark.parametrize('name', ['cpu', 'cuda', 'cuda:0', 'cuda:12', 'cuda:127', 'auto'])
def test_device_names_are_accepted(name):
    assert is_device_name(name)
    assert device_name(name) == name
    assert PredictorParameters(device=name).problems() == []


# Beyond torch's 8-bit device index (wrapped to another GPU, or a RuntimeError while
# parsing), or with a leading zero (torch refuses it).
@pytest.mark.parametrize('name', ['gpu', 'CPU', 'cuda:', 'cuda:x', 'cuda0', '', 'mps', 'cuda:128',
                                  'cuda:256', 'cuda:99999999999999999999', 'cuda:00', 'cuda:-1'])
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
def test_a_missing_gpu_is_refused_in_one_line_at_start_up(capsys):
    with pytest.raises(DeviceUnavailable, match='sees no CUDA GPU'):
        inference_device('cuda')
    config = small_config()
    with pytest.raises(DeviceUnavailable, match='use device cpu'):
        ModelRunner(NGCNet(config), make_meta(config), device='cuda:0')
    with pytest.raises(StartupError, match="device 'cuda'.*sees no CUDA GPU"):
        build_core(dataclasses.replace(load_parameters(), device='cuda'))
    assert bench.main(['--sections', 'training', '--device', 'cuda']) == 2
    assert 'sees no CUDA GPU' in capsys.readouterr().err
    # train refuses before it reads any data (there is none at 'nowhere').
    assert train.main(['--data', 'cmu-li', '--data-dir', 'nowhere', '--out', 'unused',
                       '--device', 'cuda']) == 2
    assert 'sees no CUDA GPU' in capsys.readouterr().err


@without_gpu
@pytest.mark.skipif(not CMU_LI.is_dir(), reason='needs ../shared/data/cmu_li')
def test_evaluate_refuses_a_missing_gpu(capsys):
    assert evaluate.main(['--dataset', 'cmu-li', '--data-dir', str(CMU_LI), '--model',
                          str(REPO / 'models' / 'cmu_table3_gate_only.pt'),
                          '--device', 'cuda']) == 2
    assert 'sees no CUDA GPU' in capsys.readouterr().err


def test_replay_workers_are_refused_on_a_gpu_before_the_model_loads(tmp_path, monkeypatch):
    """Forked workers and CUDA do not mix: refused before anything loads (the device is
    taken for a GPU here, whether or not one is there, and loading would fail the test)."""
    monkeypatch.setattr(offline_replay, 'inference_device', lambda name: torch.device('cuda'))
    monkeypatch.setattr(offline_replay, '_core', lambda params: pytest.fail('model loaded'))
    params = dataclasses.replace(load_parameters(), device='cuda')
    with pytest.raises(ConfigurationError, match='workers=2 with device cuda'):
        offline_replay.run_offline_replay(REPO / 'bags' / 'demo_walk', tmp_path / 'out',
                                          params, progress=False, workers=2)


def test_the_cpu_is_the_default_and_runs_onnx_runtime():
    assert PredictorParameters().device == 'cpu'
    runner = ModelRunner.from_checkpoint()
    assert runner.device == torch.device('cpu') and runner.engine == 'onnx'
    if not HAS_GPU:  # 'auto' without a GPU: the CPU's ONNX Runtime session
        assert ModelRunner.from_checkpoint(device='auto').engine == 'onnx'
    # 'auto' with a reduced precision means the CPU, where the precisions are.
    assert ModelRunner.from_checkpoint(precision='int8', device='auto').device.type == 'cpu'


def test_gpu_rows_name_the_device_and_set_no_cpu_floor():
    """bench's rows for a replay and a training run on a GPU name it and set no CPU floor
    against it; the CPU's rows keep their thread counts and floors."""
    floor = Floor(small_config(), 1, 0.001, 1_000_000, {})

    def rows_for(device):
        replay = ReplayResult('bags/x', 1, 1, 0, 30, 30, 1.0, 0.5, 0.4, 0.1, device)
        return replay_rows([replay], 100.0, 1, {1: floor})

    (gpu, gpu_alone), (cpu, cpu_alone) = rows_for('cuda:0'), rows_for('cpu')
    assert 'on cuda:0' in gpu[0] and 'floor' not in gpu[2]
    assert 'on cuda:0' in gpu_alone[0] and 'floor' not in gpu_alone[2]
    assert '1 thread' in cpu[0] and 'x floor' in cpu[2] and 'floor' in cpu_alone[2]
    assert 'µs per frame' not in cpu[2]  # a replay that timed no stages shows none
    ((_, config, value),) = training_rows(TrainingResult(25, 10, 10, 16, 2, 480, 2.0, 'cuda:0'),
                                          floor)
    assert 'on cuda:0' in config and 'floor' not in value
    ((_, config, value),) = training_rows(TrainingResult(25, 10, 10, 16, 2, 480, 2.0), floor)
    assert '2 threads' in config and 'floor' in value


@needs_gpu
def test_the_gpu_network_equals_the_cpu_one_within_float_tolerance():
    gpu = ModelRunner.from_checkpoint(device='cuda', engine='torch')
    assert gpu.network is None and next(gpu.model.parameters()).is_cuda
    assert_gpu_matches_the_cpu(gpu)


@needs_gpu
def test_the_gpu_refuses_the_cpu_only_paths():
    config = small_config()
    with pytest.raises(ValueError, match='precision int8 runs on ONNX Runtime on the CPU'):
        ModelRunner(NGCNet(config), make_meta(config), 'onnx', 'int8', device='cuda')
    if not cuda_provider_available():
        with pytest.raises(ValueError, match='no CUDA provider'):
            ModelRunner(NGCNet(config), make_meta(config), 'onnx', device='cuda')
