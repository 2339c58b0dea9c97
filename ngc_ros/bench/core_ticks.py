"""Tick latency of the inference core: one frame in, one prediction out (push + step).

The frames are the synthetic motion stamped at a tracker rate; every push brings a new
frame, so every step runs the network (no cached prediction is timed). Wall time is
what a caller waits; the thread's CPU time beside it shows how much of that wait was
other processes holding the cores. Each tick is timed by stage too (:data:`STAGES`: the
calls ``step`` makes, made one by one), so the work around the network is seen beside it.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ngc_ros.bench.shapes import bench_checkpoint, skeleton_motion
from ngc_ros.core.predictor_core import Frame, PredictorCore, infer_plans
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import Percentiles, percentiles

START_NS = 1_000_000_000_000
INPUT_RATE_HZ = 30.0
#: A tick's stages: the frame into the buffer; the window resampled and put in the body
#: frame; the network with its CRF decoding (one ONNX Runtime call); the label filter,
#: the blend, the bounds and the prediction object.
STAGES = ('push', 'prepare', 'network', 'finish')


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
    #: Median wall time of each of :data:`STAGES` (ms).
    stage_p50_ms: dict[str, float] = field(default_factory=dict)


class TickTimes(NamedTuple):
    """What :func:`measure_ticks` measured."""

    wall: Percentiles
    cpu_p50_ms: float
    stage_p50_ms: dict[str, float]


def measure_ticks(core: PredictorCore, motion: np.ndarray, ticks: int, warmup: int,
                  budget_s: float, rate_hz: float = INPUT_RATE_HZ) -> TickTimes:
    """Wall percentiles, median CPU ms and median ms per stage of ``ticks`` push + step
    calls that infer (``step`` as its three calls, timed each).

    Measuring stops early once ``budget_s`` have passed after the warm-up (a slow shape,
    e.g. two threads on a busy machine, then gets fewer samples; the count says how many).
    """
    if warmup < 1 or ticks < 1:
        raise ValueError(f'need at least one warm-up and one timed tick (got {warmup}, {ticks})')
    period_ns = round(1e9 / rate_hz)
    wall: list[float] = []
    cpu: list[float] = []
    stages: list[tuple[float, ...]] = []
    frame_index = 0
    deadline = float('inf')  # set once the warm-up ticks are done
    while len(wall) < warmup + ticks and time.monotonic() < deadline:
        frame = Frame(START_NS + frame_index * period_ns, motion[frame_index % len(motion)],
                      'world')
        frame_index += 1
        start, cpu_start = time.perf_counter(), time.thread_time()
        core.push(0, frame)
        pushed = time.perf_counter()
        plan = core.prepare([0])
        prepared = time.perf_counter()
        out = infer_plans(core.runner, [plan])[0]
        inferred = time.perf_counter()
        core.finish(plan, out)
        cpu_end, end = time.thread_time(), time.perf_counter()
        if out is not None:
            wall.append(end - start)
            cpu.append(cpu_end - cpu_start)
            stages.append((pushed - start, prepared - pushed, inferred - prepared,
                           end - inferred))
            if len(wall) == warmup:
                deadline = time.monotonic() + budget_s
    stage_ms = 1e3 * np.median(np.array(stages[warmup:]), axis=0)
    return TickTimes(percentiles(wall[warmup:]), 1e3 * float(np.median(cpu[warmup:])),
                     dict(zip(STAGES, stage_ms.tolist(), strict=True)))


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
            times = measure_ticks(core, motion, ticks, warmup, budget_s)
        results.append(TickResult(shape, *times))
    return results
