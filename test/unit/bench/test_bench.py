"""The benchmark's measurements run on real parts and report what they measured."""
import os

import numpy as np
import pytest

from ngc_ros.bench.core_ticks import STAGES, TickShape, measure_ticks
from ngc_ros.bench.proc_stats import cpu_percent, sample_process
from ngc_ros.bench.shapes import bench_checkpoint, skeleton_motion
from ngc_ros.cli import bench
from ngc_ros.core.predictor_core import Frame, PredictorCore
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import percentiles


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
    wall, cpu_ms, stages = measure_ticks(core, skeleton_motion(25, fps=30.0), ticks=15,
                                         warmup=3, budget_s=60.0)
    assert wall.count == 15 and core.stats.inferences == 18
    assert 0 < wall.p50_ms <= wall.p99_ms <= wall.max_ms and cpu_ms > 0
    assert tuple(stages) == STAGES and all(ms > 0 for ms in stages.values())
    # the stages are the tick's parts: their medians cannot add up to far more than it
    assert sum(stages.values()) <= 2 * wall.max_ms


def test_full_grid_covers_every_requested_shape():
    shapes = bench.full_grid()
    on_onnx = {(s.num_joints, s.tau, s.horizon, s.threads) for s in shapes
               if s.engine == 'onnx' and s.precision == 'float32'}
    assert on_onnx == {(n, t, h, k) for n in (25, 32) for t in (10, 50) for h in (10, 25)
                       for k in (1, 2)}
    assert {s for s in shapes if s.engine == 'torch'} == {TickShape(25, 10, 10, k, 'torch')
                                                         for k in (1, 2)}
    assert [s for s in shapes if s.precision != 'float32'] == [
        TickShape(25, 10, 10, 1, 'onnx', 'int8')]
    assert [s.path for s in shapes[:4]] == ['torch', 'ONNX Runtime', 'ONNX Runtime, int8',
                                            'torch']










def test_bench_cli_refuses_a_missing_model(tmp_path, capsys):
    assert bench.main(['--model', str(tmp_path / 'none.pt'), '--sections', 'ticks']) == 2
    assert 'checkpoint not found' in capsys.readouterr().err
