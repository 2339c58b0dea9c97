"""The benchmark's measurements run on real parts and report what they measured."""
import os

import numpy as np
import pytest
from bag_helpers import write_ntu_checkpoint

from ngc_ros.bench.core_ticks import TickShape, measure_ticks
from ngc_ros.bench.dds_latency import measure_dds
from ngc_ros.bench.proc_stats import cpu_percent, sample_process
from ngc_ros.bench.replay_throughput import measure_replay, synthetic_bag
from ngc_ros.bench.shapes import bench_checkpoint, skeleton_motion
from ngc_ros.bench.training_throughput import measure_training
from ngc_ros.cli import bench
from ngc_ros.core.predictor_core import Frame, PredictorCore
from ngc_ros.model.precision import supported_precisions
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import percentiles

DOMAIN_ID = 201 + os.getpid() % 30


@pytest.fixture(scope='module')
def ntu_model(tmp_path_factory):
    """A small random ntu-25 model with the CMU clips' tau and horizon (10, 10)."""
    return write_ntu_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt')


def test_percentiles_in_milliseconds():
    p = percentiles(np.arange(1, 101) / 1000.0)
    assert (p.p50_ms, p.max_ms, p.count) == (50.5, 100.0, 100)
    assert p.p99_ms == pytest.approx(99.01)
    with pytest.raises(ValueError):
        percentiles([])


def test_process_sample_sees_cpu_time_and_memory():
    first = sample_process(os.getpid())
    sum(i * i for i in range(3_000_000))
    second = sample_process(os.getpid())
    assert second.cpu_s > first.cpu_s and first.rss_mb > 10
    assert 0 < cpu_percent(first, second) <= 100 * os.cpu_count()


@pytest.mark.parametrize('joints', [25, 32])
def test_bench_checkpoints_predict_from_the_bench_motion(tmp_path, joints):
    path = bench_checkpoint(tmp_path / 'm.pt', joints, tau=10, horizon=25)
    core = PredictorCore(ModelRunner.from_checkpoint(path))
    motion = skeleton_motion(joints, fps=30.0)
    assert motion.shape[1:] == (joints, 3) and np.isfinite(motion).all()
    predictions = []
    for i in range(20):
        core.push(0, Frame(10**9 + i * 33_333_333, motion[i], 'world'))
        predictions.append(core.step(0))
    last = predictions[-1]
    assert last is not None and last.future.shape == (25, joints, 3)
    assert np.isfinite(last.future).all()


def test_measure_ticks_times_only_ticks_that_infer(ntu_model):
    core = PredictorCore(ModelRunner.from_checkpoint(ntu_model))
    wall, cpu_ms = measure_ticks(core, skeleton_motion(25, fps=30.0), ticks=15, warmup=3,
                                 budget_s=60.0)
    assert wall.count == 15 and core.stats.inferences == 18
    assert 0 < wall.p50_ms <= wall.p99_ms <= wall.max_ms and cpu_ms > 0


def test_full_grid_covers_every_requested_shape():
    shapes = bench.full_grid()
    fused = {(s.num_joints, s.tau, s.horizon, s.threads) for s in shapes if s.fused}
    assert fused == {(n, t, h, k) for n in (25, 32) for t in (10, 50) for h in (10, 25)
                     for k in (1, 2)}
    assert {s for s in shapes if not s.fused} == {TickShape(25, 10, 10, k, False)
                                                  for k in (1, 2)}
    libraries = [s for s in shapes if s.library is not None]  # the machine's other choice
    assert [(s.num_joints, s.tau, s.horizon, s.threads) for s in libraries] == [(25, 10, 10, 1)]


def test_dds_latency_against_the_real_node(ntu_model, tmp_path):
    (result,) = measure_dds(ntu_model, tmp_path, [30.0], seconds=4.0, domain_id=DOMAIN_ID)
    assert result.sent == 120 and 0 < result.received <= result.sent
    assert result.latency.count == result.received and result.latency.p50_ms > 0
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
    assert out.count('| offline replay (') == 4  # one-by-one and batched, 1 and 2 threads
    for needle in ('| machine | CPU |', 'torch', 'rclpy', '--quick',
                   'N 25, τ 10, H 10, 1 thread, plain', 'N 25, τ 10, H 10, 1 thread, fused',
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
    precisions = supported_precisions()
    assert len(measured) == 3 + 4 + 1 + 1 + 4 + len(precisions)
    assert precisions[0] == 'float32'
    assert [out.index(f'| {p} | p50 ') for p in precisions] == sorted(
        out.index(f'| {p} | p50 ') for p in precisions)  # side by side, float32 first
    assert all('x floor' in line for line in measured)


def test_bench_cli_refuses_a_missing_model(tmp_path, capsys):
    assert bench.main(['--model', str(tmp_path / 'none.pt'), '--sections', 'ticks']) == 2
    assert 'checkpoint not found' in capsys.readouterr().err
