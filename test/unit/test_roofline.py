"""The roofline counts exactly the fused path's products and times them."""
import pytest
import torch
from model_helpers import small_config

from ngc_ros.bench import report
from ngc_ros.bench.core_ticks import TickResult, TickShape
from ngc_ros.bench.roofline import (
    Floors,
    Peak,
    Product,
    flops_by_stage,
    measure_floor,
    network_products,
)
from ngc_ros.model.fast_inference import FusedNGC
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import Percentiles

CONFIGS = {
    'small': dict(),
    'unidirectional LSTM': dict(bidirectional=False),
    'without non-local attention': dict(nonlocal_attention=False),
    'odd sizes': dict(qk_gcn_dims=(5, 2), value_gcn_dims=(6, 3), tc_channels=7,
                      action_kernel=5, lstm_layers=3),
}


def _fused_weight_shapes(fused: FusedNGC) -> list[tuple[int, ...]]:
    """The (k, n) (or stacked (g, k, n)) shape of every matrix the fused forward multiplies."""
    shapes = [tuple(fused.embed_weight.shape)]
    for input_weight, _, recurrent in fused.lstm.layers:
        shapes += [input_weight.shape, recurrent.shape if recurrent.shape[0] > 1
                   else recurrent.shape[1:]]
    shapes += [tuple(fused.first_weight.shape), tuple(fused.second_weight.shape)]
    if fused.tc is not None:
        expand, _, contract, _ = fused.tc
        shapes += [tuple(expand.shape), tuple(contract.shape)]
    shapes += [tuple(fused.context[0].shape), fused.delta_p_weight.shape,
               fused.step_weight.shape, fused.readout[0].shape]
    shapes += [tuple(weight.shape) for weight, *_ in fused.action_layers]
    shapes.append(tuple(fused.classifier.weight.t().shape))
    return [tuple(s) for s in shapes]


def _weight_shape(p: Product) -> tuple[int, ...]:
    """The weight operand of a product: the left one in the temporal convolutions."""
    if 'temporal convolutions' in p.name:
        return p.groups, p.m, p.k
    return (p.groups, p.k, p.n) if p.groups > 1 else (p.k, p.n)


@pytest.mark.parametrize('name', CONFIGS)
def test_products_are_the_fused_paths_matrices(name):
    config = small_config(**CONFIGS[name])
    torch.manual_seed(0)
    fused = FusedNGC(NGCNet(config).eval())
    batch = 3
    products = [p for p in network_products(config, batch)
                if p.name not in ('Q K^T', 'attention x V')]  # activations by activations
    assert [_weight_shape(p) for p in products] == _fused_weight_shapes(fused)
    rows = {p.name: p.m for p in products}
    assert rows['layer 1 input projection'] == batch * config.tau  # all steps in one product
    assert rows['layer 1 recurrent steps'] == batch
    recurrent = next(p for p in products if p.name == 'layer 1 recurrent steps')
    assert recurrent.calls == config.tau - 1 and recurrent.groups == config.directions


def test_default_model_flops_by_hand():
    c = ModelRunner.from_checkpoint().meta.config
    stages = flops_by_stage(network_products(c, 1))
    # 4 layers: input 75 (then 400) -> 2 x 800 gates for 10 steps, 9 recurrent steps of
    # 2 x (200 x 800); 2 FLOPs per multiply-add.
    lstm = 2 * (10 * 75 * 1600 + 3 * 10 * 400 * 1600 + 4 * 9 * 2 * 200 * 800)
    assert stages['Bi-LSTM'] == lstm
    assert 79e6 < sum(stages.values()) < 82e6  # ~80 MFLOP per window
    assert sum(p.flops for p in network_products(c, 32)) == 32 * sum(stages.values())


def test_floor_is_timed_per_stage_and_shared_between_equal_shapes():
    config = small_config()
    floor = measure_floor(config, batch=2, repeats=3, min_time_s=0.0)
    assert floor.seconds > 0 and floor.flops == sum(p.flops for p in network_products(config, 2))
    assert list(floor.stage_seconds) == list(flops_by_stage(network_products(config, 2)))
    assert floor.windows_per_s == pytest.approx(2 / floor.seconds)
    floors = Floors(repeats=3, min_time_s=0.0)
    first = floors.get(config, 1)
    assert floors.get(config.replace(displacement_scale=0.5), 1) is first  # same products
    assert floors.get(config, 2) is not first


def test_rows_print_their_ratio_to_the_floor():
    floor = measure_floor(small_config(), batch=1, repeats=3, min_time_s=0.0)
    latency = Percentiles(2 * floor.ms, 3 * floor.ms, 4 * floor.ms, 10)
    result = TickResult(TickShape(5, 6, 4, 1), latency, 1.0)
    (row,) = report.tick_rows([result], [floor])
    assert f'p50 2.00x / p99 3.00x floor ({floor.ms:.2f} ms)' in row[2]
    peak_rows = report.roofline_rows(Peak(8, {'numpy': 100.0, 'torch': 90.0}), [floor])
    assert peak_rows[0][2] == '100.0 GFLOP/s (numpy 100.0 · torch 90.0 GFLOP/s)'
    assert 'ms per window' in peak_rows[1][2]
