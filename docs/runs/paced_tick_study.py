"""Why a tick paced at 30 Hz is slower than ticks back to back (issue 25, the cold-cache
effect between frames): the shipped default model's core tick, one thread, ONNX Runtime,
with no gap and under six ways of waiting for the next frame, in turns, in one process.

    python docs/runs/paced_tick_study.py [--ticks 150] [--rounds 3]

* ``back-to-back``: the next frame at once (what ``bench --sections ticks`` times);
* ``sleep``: the node's way, the thread sleeps until the next 30 Hz frame is due;
* ``spin``: the thread busy-waits the whole gap (keeps the core awake: an upper bound on
  what staying warm buys, at the price of a whole core);
* ``sleep+spin N ms``: sleeps, then busy-waits the last ``N`` ms before the frame is due
  (2, 5, 15);
* ``sleep+touch``: sleeps, then re-reads the model's weights (a pass over the ONNX
  initialisers) 2 ms before the frame, to tell a cold cache from a cold core.

Printed per mode: wall p50 / p99 of the timed push + step, and the thread's CPU p50.
If ``spin`` brings the paced tick to the back-to-back one and ``sleep+touch`` does not,
the cause is the core's idle state (clock and wake-up), not the cache.
"""
from __future__ import annotations

import argparse
import os
import platform
import time
from collections.abc import Callable

import numpy as np

from ngc_ros.bench.core_ticks import INPUT_RATE_HZ, START_NS
from ngc_ros.bench.shapes import skeleton_motion
from ngc_ros.core.predictor_core import Frame, PredictorCore
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import percentiles

PERIOD_S = 1.0 / INPUT_RATE_HZ


def _spin_until(deadline: float) -> None:
    while time.perf_counter() < deadline:
        pass


def _sleep_until(deadline: float) -> None:
    left = deadline - time.perf_counter()
    if left > 0:
        time.sleep(left)


def waiters(weights: list[np.ndarray]) -> dict[str, Callable[[float], None]]:
    """Each mode's wait until a frame due at ``deadline`` (perf_counter seconds)."""
    def sleep_spin(margin_s: float) -> Callable[[float], None]:
        def wait(deadline: float) -> None:
            _sleep_until(deadline - margin_s)
            _spin_until(deadline)
        return wait

    def sleep_touch(deadline: float) -> None:
        _sleep_until(deadline - 0.002)
        for array in weights:
            array.sum()
        _sleep_until(deadline)

    return {'back-to-back': lambda deadline: None, 'sleep': _sleep_until,
            'spin': _spin_until, 'sleep+spin 2 ms': sleep_spin(0.002),
            'sleep+spin 5 ms': sleep_spin(0.005), 'sleep+spin 15 ms': sleep_spin(0.015),
            'sleep+touch': sleep_touch}


def run_mode(core: PredictorCore, motion: np.ndarray, wait: Callable[[float], None],
             body: int, ticks: int, warmup: int = 10) -> tuple[list[float], list[float]]:
    """(wall s, CPU s) of ``ticks`` timed push + step calls on a fresh body, each frame
    waited for by ``wait``."""
    period_ns = round(1e9 / INPUT_RATE_HZ)
    wall: list[float] = []
    cpu: list[float] = []
    index, due = 0, time.perf_counter()
    while len(wall) < warmup + ticks:
        due += PERIOD_S
        wait(due)
        frame = Frame(START_NS + index * period_ns, motion[index % len(motion)], 'world')
        index += 1
        start, cpu_start = time.perf_counter(), time.thread_time()
        core.push(body, frame)
        prediction = core.step(body)
        cpu_end, end = time.thread_time(), time.perf_counter()
        if prediction is not None:
            wall.append(end - start)
            cpu.append(cpu_end - cpu_start)
    return wall[warmup:], cpu[warmup:]


def initialisers(runner: ModelRunner) -> list[np.ndarray]:
    """The ONNX graph's weights as arrays (what ``sleep+touch`` reads)."""
    import onnx
    from onnx import numpy_helper
    graph = onnx.load_from_string(runner.network.graph).graph
    return [numpy_helper.to_array(t) for t in graph.initializer]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--ticks', type=int, default=150)
    parser.add_argument('--rounds', type=int, default=3)
    args = parser.parse_args()
    runner = ModelRunner.from_checkpoint(None, threads=1)
    core = PredictorCore(runner)
    motion = skeleton_motion(25, INPUT_RATE_HZ)
    modes = waiters(initialisers(runner))
    samples: dict[str, tuple[list[float], list[float]]] = {m: ([], []) for m in modes}
    body = 0
    print(f'# {platform.processor() or platform.machine()}, load {os.getloadavg()}, '
          f'{args.rounds} rounds x {args.ticks} ticks per mode, in turns')
    with compute_threads(1):
        for _ in range(args.rounds):
            for name, wait in modes.items():
                body += 1  # a fresh body each run: every tick infers from its own window
                wall, cpu = run_mode(core, motion, wait, body, args.ticks)
                samples[name][0].extend(wall)
                samples[name][1].extend(cpu)
                core.forget(body)
    print('| wait between frames | wall p50 / p99 ms | CPU p50 ms |')
    print('|---|---|---|')
    for name, (wall, cpu) in samples.items():
        p = percentiles(wall)
        print(f'| {name} | {p.p50_ms:.2f} / {p.p99_ms:.2f} | {1e3 * np.median(cpu):.2f} |')
    print(f'# load at end {os.getloadavg()}')


if __name__ == '__main__':
    main()
