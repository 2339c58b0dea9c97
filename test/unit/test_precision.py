"""Reduced-precision inference: float32 unchanged, bfloat16 and int8 close on real windows,
and a clear refusal where the CPU lacks the feature (its flags given as an argument)."""
import numpy as np
import pytest
import torch
from model_helpers import make_meta, small_config

from ngc_ros.cli.replay import build_parser
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.model.fast_inference import FusedNGC
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.precision import (
    PRECISIONS,
    PrecisionUnsupported,
    check_precision,
    cpu_flags,
    reduced_precision,
    supported_precisions,
)
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.training.data_sources import cmu_clips_data
from ngc_ros.training.heldout import per_horizon_error

REDUCED = [p for p in PRECISIONS if p != 'float32']
#: Stated tolerances against float32 on the held-out CMU windows (default model), metres:
#: (largest coordinate difference, mean coordinate difference). Measured on an Intel Xeon
#: with AMX and VNNI, shipped model (epoch 5): bfloat16 6.6 mm / 0.023 mm, int8 48 mm /
#: 0.106 mm (99.9 % of coordinates within 1.8 and 8.2 mm; the epoch-6 export before it
#: had 3.1 and 29.5 mm largest, the model before that 2.2 / 0.011 and 11.7 / 0.075 mm).
#: The largest difference is one coordinate of one window far out in the tail; the
#: issue's goals, checked below, are on the mean error and the labels.
TOLERANCE_M = {'bfloat16': (0.01, 0.0001), 'int8': (0.06, 0.0005)}


def _skip_unsupported(precision: str) -> None:
    try:
        check_precision(precision)
    except PrecisionUnsupported as error:
        pytest.skip(str(error))


@pytest.fixture(scope='module')
def heldout():
    """The default model's float32 outputs on the held-out CMU windows (last quarter of
    each real clip, body frame), computed 32 windows per call."""
    if not default_cmu_dir().exists():
        pytest.skip('CMU clips not present')
    runner = ModelRunner.from_checkpoint()
    meta = runner.meta
    val = cmu_clips_data(default_cmu_dir(), meta.tau, meta.horizon, meta.frame_period_s).val
    return val, _infer_all(runner, val.observed)


def _infer_all(runner: ModelRunner, observed: np.ndarray, batch: int = 32):
    outs = [runner.infer(observed[i:i + batch]) for i in range(0, len(observed), batch)]
    return (np.concatenate([o.future for o in outs]),
            np.concatenate([o.label_path for o in outs]))


def test_float32_is_the_fused_path_bit_for_bit():
    config = small_config()
    torch.manual_seed(0)
    model = NGCNet(config).eval()
    meta = make_meta(config)
    fused = FusedNGC(model)
    assert reduced_precision(fused, 'float32') is fused
    default = ModelRunner(model, meta, fused=True)
    explicit = ModelRunner(model, meta, fused=True, precision='float32', cpu_flags=frozenset())
    assert type(explicit.fused) is FusedNGC and type(explicit.fused.lstm) is type(fused.lstm)
    windows = np.random.default_rng(0).normal(scale=0.3, size=(4, config.tau,
                                                                config.num_joints, 3))
    a, b = default.infer(windows), explicit.infer(windows)
    assert np.array_equal(a.future, b.future) and np.array_equal(a.scores, b.scores)
    assert np.array_equal(a.label_path, b.label_path)


@pytest.mark.parametrize('precision', REDUCED)
def test_reduced_precision_is_close_to_float32_on_real_windows(heldout, precision):
    _skip_unsupported(precision)
    val, (future32, labels32) = heldout
    runner = ModelRunner.from_checkpoint(precision=precision)
    assert type(runner.fused.lstm).__name__ != 'NumpyLSTM'  # really the reduced path
    future, labels = _infer_all(runner, val.observed)
    difference = np.abs(future - future32)
    largest, mean = TOLERANCE_M[precision]
    assert 0 < difference.max() <= largest and difference.mean() <= mean
    # The goals: mean joint error per horizon within 1 %, >= 99 % same labels.
    error32, error = (per_horizon_error(f, val.future) for f in (future32, future))
    assert np.all(np.abs(error / error32 - 1) <= 0.01)
    assert (labels == labels32).mean() >= 0.99


@pytest.mark.parametrize('precision', REDUCED)
def test_reduced_precision_batched_equals_one_by_one_within_tolerance(heldout, precision):
    """Batch 32 runs the recurrent steps in the reduced kernel, batch 1 in numpy."""
    _skip_unsupported(precision)
    val, _ = heldout
    runner = ModelRunner.from_checkpoint(precision=precision)
    windows = val.observed[:32]
    batched, _ = _infer_all(runner, windows)
    single, _ = _infer_all(runner, windows, batch=1)
    largest, mean = TOLERANCE_M[precision]
    assert np.abs(batched - single).max() <= largest
    assert np.abs(batched - single).mean() <= mean


def test_refusal_names_the_missing_cpu_feature():
    no_bf16 = frozenset({'fpu', 'sse2', 'avx2', 'fma'})
    with pytest.raises(PrecisionUnsupported) as error:
        check_precision('bfloat16', no_bf16)
    message = str(error.value)
    assert '\n' not in message and 'AVX512-BF16 or AMX-BF16' in message
    assert 'avx512_bf16' in message and 'float32' in message
    with pytest.raises(PrecisionUnsupported, match=r'needs a CPU with AVX2'):
        check_precision('int8', frozenset({'sse2'}))
    with pytest.raises(PrecisionUnsupported, match=r'one of float32, bfloat16, int8'):
        check_precision('float16')
    check_precision('bfloat16', frozenset({'amx_bf16'}))  # either flag suffices
    assert supported_precisions(no_bf16)[:1] == ['float32'] and 'bfloat16' not in \
        supported_precisions(no_bf16)
    assert supported_precisions(frozenset()) == ['float32']


def test_the_runner_refuses_before_building_anything():
    config = small_config()
    model, meta = NGCNet(config).eval(), make_meta(config)
    with pytest.raises(PrecisionUnsupported, match='AVX512-BF16'):
        ModelRunner(model, meta, fused=True, precision='bfloat16', cpu_flags=frozenset({'avx2'}))
    with pytest.raises(ValueError, match='fused path'):
        ModelRunner(model, meta, fused=False, precision='int8', cpu_flags=frozenset({'avx2'}))


def test_this_cpus_flags_are_read():
    flags = cpu_flags()
    if flags:  # Linux: every x86-64 CPU has SSE2
        assert 'sse2' in flags or 'fp' in flags or 'neon' in flags or 'asimd' in flags


def test_precision_is_a_node_parameter_and_a_replay_flag():
    assert PredictorParameters().precision == 'float32'
    assert PredictorParameters(precision='int8').problems() == []
    (problem,) = PredictorParameters(precision='half').problems()
    assert problem.startswith('precision must be one of')
    for name in PRECISIONS:
        args = build_parser().parse_args(['bag', '--output', 'out', '--precision', name])
        assert args.precision == name
    with pytest.raises(SystemExit):
        build_parser().parse_args(['bag', '--output', 'out', '--precision', 'half'])
