"""The benchmark's end-to-end runs: DDS to a real node, offline replay, training, the bench CLI."""
import os

import pytest

from ngc_ros.bench.dds_latency import measure_dds
from ngc_ros.bench.replay_throughput import measure_replay, synthetic_bag
from ngc_ros.bench.training_throughput import measure_training
from ngc_ros.cli import bench
from ngc_ros.model.precision_names import PRECISIONS

DOMAIN_ID = 201 + os.getpid() % 30


def test_dds_latency_against_the_real_node(ntu_model, tmp_path):
    (result,) = measure_dds(ntu_model, tmp_path, [30.0], seconds=4.0, domain_id=DOMAIN_ID)
    assert result.sent == 120 and 0 < result.received <= result.sent
    assert result.latency.count == result.received and result.latency.p50_ms > 0
    p50, p99 = result.node_tick_ms  # the node's own figure, from its /diagnostics
    assert 0 < p50 <= p99 and p50 < result.latency.p50_ms
    assert result.rss_start_mb > 50 and result.rss_end_mb > 50
    assert result.cpu_start_pct > 0 and result.cpu_end_pct > 0


def test_replay_throughput_counts_the_bag(ntu_model, tmp_path):
    bag = synthetic_bag(tmp_path / 'bag')
    result = measure_replay(bag, ntu_model, tmp_path)
    assert result.frames == 600 and 0 < result.ticks <= result.frames
    assert result.bag_s == pytest.approx(20.0, abs=0.05)
    assert 0 < result.loop_s < result.wall_s
    assert result.loop_frames_per_s > result.frames_per_s > 0 and result.realtime_factor > 0
    assert 0 < result.network_s < result.loop_s
    assert result.message_frames_per_s > result.loop_frames_per_s
    two = measure_replay(bag, ntu_model, tmp_path, workers=1)
    assert (two.workers, two.frames, two.ticks) == (1, result.frames, result.ticks)
    assert 0 <= two.network_s < two.loop_s < two.wall_s


def test_training_throughput_times_the_second_epoch(tmp_path):
    result = measure_training(tmp_path, windows=32)
    assert (result.windows, result.batch_size, result.threads) == (32, 16, 2)
    assert result.sequences_per_s > 0
    assert (tmp_path / 'training_throughput' / 'model.pt').is_file()


def test_bench_cli_prints_one_table(ntu_model, tmp_path, capsys):
    code = bench.main(['--quick', '--model', str(ntu_model), '--cache-dir', str(tmp_path),
                       '--sections', 'roofline', 'ticks', 'replay', 'training', 'precision',
                       'compare'])
    out = capsys.readouterr().out
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[:2] == ['| measurement | configuration | result |', '|---|---|---|']
    assert all(line.startswith('| ') and line.endswith(' |') for line in lines[2:])
    assert out.count('| offline replay (') == 6  # 1 and 2 threads; batched with 1 and 2 workers
    for needle in ('| machine | CPU |', 'torch', 'rclpy', '--quick',
                   'N 25, τ 10, H 10, 1 thread, torch', 'N 25, τ 10, H 10, 1 thread, ONNX Runtime',
                   'N 25, τ 10, H 10, 1 thread, ONNX Runtime, int8',
                   'offline replay', 'sequences/s',
                   'NGC (', 'residual GRU seq2seq (', 'zero-velocity', 'constant-velocity'):
        assert needle in out
    assert len(list(tmp_path.glob('seq2seq_*.pt'))) == 1
    # Every latency and throughput row beside its floor, measured in the same run.
    assert '| roofline: peak float32 product rate |' in out and 'GFLOP/s' in out
    assert out.count("| roofline: floor = the network's own products") == 2  # batch 1, 32
    measured = [line for line in lines if line.startswith(('| core tick', '| offline replay',
                                                           '| network alone', '| training',
                                                           '| held-out', '| precision on'))]
    precisions = list(PRECISIONS)
    assert len(measured) == 3 + 6 + 1 + 1 + 4 + len(precisions)
    assert precisions[0] == 'float32'
    assert [out.index(f'| {p} | p50 ') for p in precisions] == sorted(
        out.index(f'| {p} | p50 ') for p in precisions)  # side by side, float32 first
    assert all('x floor' in line for line in measured)

