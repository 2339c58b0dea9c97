"""Tick latency of the inference core: one frame in, one prediction out (push + step).

The frames are the synthetic motion stamped at a tracker rate; every push brings a new
frame, so every step runs the network (no cached prediction is timed). Wall time is
what a caller waits; the thread's CPU time beside it shows how much of that wait was
other processes holding the cores.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ngc_ros.bench.shapes import bench_checkpoint, skeleton_motion
from ngc_ros.core.predictor_core import Frame, PredictorCore
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import Percentiles, percentiles

START_NS = 1_000_000_000_000
INPUT_RATE_HZ = 30.0


@dataclass(frozen=True)
class TickShape:
    """One benchmarked configuration."""

    num_joints: int
    tau: int
    horizon: int
    threads: int
    #: The runner's engine: 'onnx' (ONNX Runtime) or 'torch' (the plain torch forward).
    engine: str = 'onnx'
    precision: str = 'float32'

    @property
    def path(self) -> str:
        """Which inference path ran."""
        if self.engine == 'torch':
            return 'torch'
        return 'ONNX Runtime' + ('' if self.precision == 'float32' else f', {self.precision}')


@dataclass(frozen=True)
class TickResult:
    """Wall-clock percentiles and the median CPU time of the ticks of one shape."""

    shape: TickShape
    wall: Percentiles
    cpu_p50_ms: float


def measure_ticks(core: PredictorCore, motion: np.ndarray, ticks: int, warmup: int,
                  budget_s: float, rate_hz: float = INPUT_RATE_HZ) -> tuple[Percentiles, float]:
    """(wall percentiles, median CPU ms) of ``ticks`` push + step calls that infer.

    Measuring stops early once ``budget_s`` have passed after the warm-up (a slow shape,
    e.g. two threads on a busy machine, then gets fewer samples; the count says how many).
    """
    if warmup < 1 or ticks < 1:
        raise ValueError(f'need at least one warm-up and one timed tick (got {warmup}, {ticks})')
    period_ns = round(1e9 / rate_hz)
    wall: list[float] = []
    cpu: list[float] = []
    frame_index = 0
    deadline = float('inf')  # set once the warm-up ticks are done
    while len(wall) < warmup + ticks and time.monotonic() < deadline:
        frame = Frame(START_NS + frame_index * period_ns, motion[frame_index % len(motion)],
                      'world')
        frame_index += 1
        start, cpu_start = time.perf_counter(), time.thread_time()
        core.push(0, frame)
        prediction = core.step(0)
        cpu_end, end = time.thread_time(), time.perf_counter()
        if prediction is not None:
            wall.append(end - start)
            cpu.append(cpu_end - cpu_start)
            if len(wall) == warmup:
                deadline = time.monotonic() + budget_s
    return percentiles(wall[warmup:]), 1e3 * float(np.median(cpu[warmup:]))


def tick_grid(workdir: Path, shapes: list[TickShape], ticks: int, budget_s: float,
              warmup: int = 10) -> list[TickResult]:
    """Measure every shape (each on its own random-init checkpoint and core)."""
    results = []
    for shape in shapes:
        checkpoint = workdir / f'ticks_{shape.num_joints}_{shape.tau}_{shape.horizon}.pt'
        if not checkpoint.is_file():
            bench_checkpoint(checkpoint, shape.num_joints, shape.tau, shape.horizon)
        # As the node sets its inference_threads parameter; the block sets (and then
        # restores) torch's and numpy's counts for the work around the network.
        core = PredictorCore(ModelRunner.from_checkpoint(
            checkpoint, shape.precision, threads=shape.threads, engine=shape.engine))
        motion = skeleton_motion(shape.num_joints, INPUT_RATE_HZ)
        with compute_threads(shape.threads):
            wall, cpu = measure_ticks(core, motion, ticks, warmup, budget_s)
        results.append(TickResult(shape, wall, cpu))
    return results
