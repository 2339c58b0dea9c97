"""Offline replay throughput: the node's pipeline driven by a bag as fast as it goes.

`run_offline_replay` is timed as a user runs it (decode, core, output messages, output
bag): the whole call, loading the model included, its message loop alone (the
summary's own clock) and, within the loop, its network calls (so the message work is
the loop less those), after one untimed warm-up replay (the first call of a process
also loads message type support and the like, ~1.5 s here). It runs once with one tick
per network call (the live node's numbers bit for bit) and once batched (the default),
each on ``threads`` threads, and batched with the network calls in one and in two worker
processes (``replay --workers N``; there the loop's network time is the time it waited
for them).
The network's own throughput at 64 windows per call beside them bounds what any
one-process replay of this model can reach.
"""
from __future__ import annotations

import dataclasses
import io
import time
from contextlib import redirect_stdout
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import ngc_ros
from ngc_ros.bags.dataset_bags import StreamSettings, write_skeleton_bag
from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
from ngc_ros.bench.shapes import BASE_LAYOUT, skeleton_motion
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.data.datasets import DatasetMotion
from ngc_ros.model.devices import inference_device
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.contract import DEFAULT_BATCH_SIZE

DEMO_BAG = Path(ngc_ros.__file__).resolve().parents[1] / 'bags' / 'demo_walk'
SYNTHETIC_BAG_S = 20.0
SYNTHETIC_RATE_HZ = 30.0


@dataclass(frozen=True)
class ReplayResult:
    """Frames of a bag replayed, the bag's duration and the wall time it took."""

    bag: str
    batch_size: int
    threads: int
    #: Processes running the network calls (0: the replaying process itself).
    workers: int
    frames: int
    ticks: int
    bag_s: float
    wall_s: float
    #: The message loop alone (without loading the model and opening the bags).
    loop_s: float
    #: The network calls within the loop; the rest is decoding, resampling, encoding
    #: and writing.
    network_s: float
    #: Where the network ran ('cpu', or the GPU's torch device name).
    device: str = 'cpu'
    #: Seconds of each stage of the message work (`ngc_ros.bags.replay_summary.STAGES`).
    stage_s: dict[str, float] = dataclasses.field(default_factory=dict)

    @property
    def frames_per_s(self) -> float:
        """Input frames handled per wall-clock second of the whole call."""
        return self.frames / self.wall_s

    @property
    def realtime_factor(self) -> float:
        """Bag seconds replayed per wall-clock second of the whole call."""
        return self.bag_s / self.wall_s

    @property
    def loop_frames_per_s(self) -> float:
        """Input frames per second of the message loop."""
        return self.frames / self.loop_s

    @property
    def message_frames_per_s(self) -> float:
        """Input frames per second of the message loop without its network calls."""
        return self.frames / (self.loop_s - self.network_s)


def synthetic_bag(path: Path) -> Path:
    """A PoseArray bag of the synthetic benchmark motion, for when no demo bag is there."""
    positions = skeleton_motion(25, SYNTHETIC_RATE_HZ)[:int(SYNTHETIC_BAG_S * SYNTHETIC_RATE_HZ)]
    motion = DatasetMotion(positions[:, None], SYNTHETIC_RATE_HZ, BASE_LAYOUT, None,
                           Path('synthetic'))
    write_skeleton_bag(motion, path, StreamSettings(rate_hz=SYNTHETIC_RATE_HZ), overwrite=True)
    return path


def measure_replay(bag: Path, model: Path, workdir: Path, batch_size: int = DEFAULT_BATCH_SIZE,
                   threads: int = 1, precision: str = 'float32', workers: int = 0,
                   device: str = 'cpu') -> ReplayResult:
    """Replay ``bag`` through ``model`` into a scratch bag; its printed summary is dropped."""
    params = dataclasses.replace(load_parameters(None, str(model)), inference_threads=threads,
                                 precision=precision, device=device)
    start = time.perf_counter()
    with redirect_stdout(io.StringIO()):
        summary = run_offline_replay(bag, workdir / 'replay_output', params, overwrite=True,
                                     progress=False, batch_size=batch_size, workers=workers)
    wall_s = time.perf_counter() - start
    return ReplayResult(str(bag), batch_size, threads, workers, summary.frames, summary.ticks,
                        (summary.last_ns - summary.first_ns) / 1e9, wall_s, summary.wall_s,
                        summary.network_s, str(inference_device(device)),
                        dict(summary.stage_s))


def replay_grid(bag: Path, model: Path, workdir: Path, device: str = 'cpu'
                ) -> list[ReplayResult]:
    """One-by-one and batched replays on 1 and 2 threads, and batched with 1 and 2 worker
    processes, after an untimed warm-up; on a GPU one-by-one and batched, in one process."""
    measure_replay(bag, model, workdir, device=device)
    if inference_device(device).type != 'cpu':
        return [measure_replay(bag, model, workdir, batch_size, device=device)
                for batch_size in (1, DEFAULT_BATCH_SIZE)]
    return [*(measure_replay(bag, model, workdir, batch_size, threads)
              for threads in (1, 2) for batch_size in (1, DEFAULT_BATCH_SIZE)),
            *(measure_replay(bag, model, workdir, workers=workers) for workers in (1, 2))]


def batched_windows_per_s(model: Path, batch: int = 64, repeats: int = 5,
                          device: str = 'cpu') -> float:
    """Windows per second of the network alone at ``batch`` windows per call, 1 CPU thread
    (on a GPU: the call's wall time, the copies to and from the device included)."""
    runner = ModelRunner.from_checkpoint(model, device=device, threads=1)
    c = runner.meta.config
    windows = np.random.default_rng(0).normal(scale=0.3, size=(batch, c.tau, c.num_joints, 3))
    with compute_threads(1):
        runner.infer(windows)
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            runner.infer(windows)
            times.append(time.perf_counter() - start)
    return batch / float(np.median(times))
