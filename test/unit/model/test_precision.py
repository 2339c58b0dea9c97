"""Inference precisions: float32 is the exported graph, int8 ONNX Runtime's dynamic
quantisation of the Bi-LSTM, close to float32 on the held-out windows within stated
bounds; bfloat16 and unknown names are refused in one line saying why."""
import numpy as np
import onnx
import pytest
from model_helpers import make_meta, small_config

from ngc_ros.cli.replay import build_parser
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.evaluation.heldout import per_horizon_error
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_graph import export_graph
from ngc_ros.model.precision import (
    INT8_OPS,
    PRECISIONS,
    PrecisionUnsupported,
    check_precision,
    graph_at,
)
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.training.data_sources import cmu_clips_data

#: int8 against float32 on the 255 held-out CMU windows (the seed-0 default model of then,
#: 32 per call),
#: metres: measured on a 2-core AMD EPYC (AVX2, no VNNI) with ONNX Runtime 1.30: largest
#: coordinate difference 57 mm (one coordinate of one window, far out in the tail), mean
#: 0.11 mm; mean joint error per horizon -0.02 to -0.03 %; 99.6 % of the Viterbi labels
#: identical. The activations are quantised per call, so the batch moves these a little;
#: the bounds leave room for that and for other CPUs' kernels.
INT8_LARGEST_M, INT8_MEAN_M = 0.1, 0.0005
INT8_ERROR_CHANGE, INT8_SAME_LABELS = 0.01, 0.98


@pytest.fixture(scope='module')
def heldout():
    """The held-out CMU windows (last quarter of each real clip, body frame)."""
    if not default_cmu_dir().exists():
        pytest.skip('CMU clips not present')
    meta = ModelRunner.from_checkpoint(threads=1).meta
    return cmu_clips_data(default_cmu_dir(), meta.tau, meta.horizon, meta.frame_period_s).val


def _infer_all(runner: ModelRunner, observed: np.ndarray, batch: int = 32):
    outs = [runner.infer(observed[i:i + batch]) for i in range(0, len(observed), batch)]
    return (np.concatenate([o.future for o in outs]),
            np.concatenate([o.label_path for o in outs]))


def _small_graph() -> bytes:
    config = small_config()
    return export_graph(NGCNet(config).eval(), (0.0,) * 3, (1.0,) * 3)


def test_float32_is_the_exported_graph_and_int8_quantises_the_lstm_only():
    graph = _small_graph()
    assert graph_at(graph, 'float32') is graph
    int8 = graph_at(graph, 'int8')
    assert graph_at(graph, 'int8') == int8  # deterministic too
    ops = {node.op_type for node in onnx.load_from_string(int8).graph.node}
    assert 'DynamicQuantizeLSTM' in ops and 'LSTM' not in ops and INT8_OPS == ('LSTM',)
    assert 'MatMulInteger' not in ops and 'ConvInteger' not in ops


def test_int8_is_close_to_float32_on_real_windows(heldout):
    float32 = _infer_all(ModelRunner.from_checkpoint(threads=1), heldout.observed)
    int8 = _infer_all(ModelRunner.from_checkpoint(precision='int8', threads=1),
                      heldout.observed)
    difference = np.abs(int8[0] - float32[0])
    assert 0 < difference.max() <= INT8_LARGEST_M and difference.mean() <= INT8_MEAN_M
    error32, error8 = (per_horizon_error(f, heldout.future) for f in (float32[0], int8[0]))
    assert np.all(np.abs(error8 / error32 - 1) <= INT8_ERROR_CHANGE)
    assert (int8[1] == float32[1]).mean() >= INT8_SAME_LABELS


def test_int8_batched_equals_one_by_one_within_its_bounds(heldout):
    runner = ModelRunner.from_checkpoint(precision='int8', threads=1)
    windows = heldout.observed[:32]
    batched, _ = _infer_all(runner, windows)
    single, _ = _infer_all(runner, windows, batch=1)
    assert np.abs(batched - single).max() <= INT8_LARGEST_M
    assert np.abs(batched - single).mean() <= INT8_MEAN_M


def test_bfloat16_and_unknown_names_are_refused_in_one_line_saying_why():
    with pytest.raises(PrecisionUnsupported) as refused:
        check_precision('bfloat16')
    message = str(refused.value)
    assert '\n' not in message and 'LSTM operator has no bfloat16' in message
    assert 'float32' in message
    with pytest.raises(PrecisionUnsupported, match=r'one of float32, int8'):
        check_precision('float16')
    config = small_config()
    with pytest.raises(PrecisionUnsupported, match='bfloat16 is not offered'):
        ModelRunner(NGCNet(config).eval(), make_meta(config), 'onnx', precision='bfloat16')
    with pytest.raises(ValueError, match='int8 runs on ONNX Runtime on the CPU only'):
        ModelRunner(NGCNet(config).eval(), make_meta(config), 'torch', precision='int8')


def test_precision_is_a_node_parameter_and_a_replay_flag():
    assert PredictorParameters().precision == 'float32'
    assert PredictorParameters(precision='int8').problems() == []
    (problem,) = PredictorParameters(precision='half').problems()
    assert problem.startswith('precision must be one of')
    (problem,) = PredictorParameters(precision='bfloat16').problems()
    assert 'bfloat16 is not offered' in problem and 'LSTM operator has no bfloat16' in problem
    for name in PRECISIONS:
        args = build_parser().parse_args(['bag', '--output', 'out', '--precision', name])
        assert args.precision == name
    with pytest.raises(SystemExit):
        build_parser().parse_args(['bag', '--output', 'out', '--precision', 'bfloat16'])
