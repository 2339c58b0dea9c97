"""The roofline counts exactly the products of the graph the runner runs, and times them."""
from collections import Counter

import onnx
import pytest
from model_helpers import small_config

from ngc_ros.bench import report
from ngc_ros.bench.core_ticks import TickResult, TickShape
from ngc_ros.bench.roofline import (
    Floors,
    Peak,
    flops_by_stage,
    measure_floor,
    network_products,
)
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_graph import export_graph
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import Percentiles

CONFIGS = {
    'small': dict(),
    'unidirectional LSTM': dict(bidirectional=False),
    'without non-local attention': dict(nonlocal_attention=False),
    'odd sizes': dict(qk_gcn_dims=(5, 2), value_gcn_dims=(6, 3), tc_channels=7,
                      action_kernel=5, lstm_layers=3),
}


@pytest.mark.parametrize('name', CONFIGS)
def test_products_are_the_product_nodes_of_the_runners_graph(name):
    config = small_config(**CONFIGS[name])
    graph = onnx.load_from_string(export_graph(NGCNet(config).eval(), (0.0,) * 3, (1.0,) * 3))
    kinds = Counter(node.op_type for node in graph.graph.node)
    batch = 3
    products = network_products(config, batch)
    # One product per MatMul, Gemm and Conv node, two per LSTM node (the projection of
    # all steps' inputs, then the recurrent steps), but for the two convolutions of the
    # action decoder's frame-index map: constants, which ONNX Runtime folds.
    assert len(products) == (kinds['MatMul'] + kinds['Gemm'] + kinds['Conv'] - 2
                             + 2 * kinds['LSTM'])
    assert not [p for p in products if '/semantics/' in p.name]
    assert kinds['LSTM'] == config.lstm_layers
    first_lstm = [p for p in products if p.name.endswith('/lstm/LSTM')]
    projection, recurrent = first_lstm
    assert (projection.m, projection.k) == (batch * config.tau, config.pose_size)
    assert (recurrent.groups, recurrent.m, recurrent.calls) == (config.directions, batch,
                                                                config.tau)
    assert {p.stage for p in products} <= {'encoder', 'nonlocal gcn', 'motion decoder',
                                           'action decoder'}
    # Every product grows with the batch (the action decoder's constant map is folded).
    single = sum(p.flops for p in network_products(config, 1))
    assert sum(p.flops for p in products) == batch * single


def test_default_model_flops_by_hand():
    c = ModelRunner.from_checkpoint(threads=1).meta.config
    stages = flops_by_stage(network_products(c, 1))
    # 4 layers: input 75 (then 400) -> 2 x 800 gates for 10 steps, 10 recurrent steps of
    # 2 x (200 x 800); the embedding (75 x 75) and the graph convolution (X W then A, 25
    # joints) before them; 2 FLOPs per multiply-add.
    lstm = 2 * (10 * 75 * 1600 + 3 * 10 * 400 * 1600 + 4 * 10 * 2 * 200 * 800)
    assert stages['encoder'] == lstm + 2 * (10 * 75 * 75 + 250 * 3 * 3 + 10 * 25 * 25 * 3)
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
    assert 'by stage' not in row[2]
    staged = TickResult(TickShape(5, 6, 4, 1), latency, 1.0,
                        {'push': 0.1, 'prepare': 0.25, 'network': 3.0, 'finish': 0.5})
    (row,) = report.tick_rows([staged], [floor])
    assert row[2].endswith('by stage, p50: push 0.10 · prepare 0.25 · network 3.00 · '
                           'finish 0.50 ms')
    peak_rows = report.roofline_rows(Peak(8, {'numpy': 100.0, 'torch': 90.0}), [floor])
    assert peak_rows[0][2] == '100.0 GFLOP/s (numpy 100.0 · torch 90.0 GFLOP/s)'
    assert 'ms per window' in peak_rows[1][2]
