"""Training throughput: sequences per second of the real Trainer on the default config.

The windows come from the synthetic benchmark motion (speed does not depend on the
data); a tiny validation set keeps the per-epoch evaluation negligible. The first
epoch warms up; the figure is the second epoch's (train + evaluation, without the
checkpoint writing, which the Trainer does not count in its epoch time).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ngc_ros.bench.shapes import bench_meta, skeleton_motion
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.data.windows import WindowSet, sliding_windows
from ngc_ros.model.devices import inference_device
from ngc_ros.training.recipe import TrainingConfig
from ngc_ros.training.trainer import Trainer, TrainSettings

VALIDATION_WINDOWS = 16


@dataclass(frozen=True)
class TrainingResult:
    """Throughput of one configuration."""

    num_joints: int
    tau: int
    horizon: int
    batch_size: int
    threads: int
    windows: int
    epoch_s: float
    #: Where the Trainer ran ('cpu', or the GPU's torch device name).
    device: str = 'cpu'

    @property
    def sequences_per_s(self) -> float:
        """Training windows per second of the measured epoch."""
        return self.windows / self.epoch_s


def measure_training(workdir: Path, windows: int, threads: int = 2, num_joints: int = 25,
                     tau: int = 10, horizon: int = 10, device: str = 'cpu') -> TrainingResult:
    """Two epochs of ``windows`` training windows on ``device``; the second one is timed."""
    meta = bench_meta(num_joints, tau, horizon)
    motion = skeleton_motion(num_joints, 1.0 / meta.frame_period_s)
    labels = np.zeros(len(motion), np.int64)
    data = sliding_windows(motion, labels, tau, horizon)
    if len(data) < windows + VALIDATION_WINDOWS:
        raise ValueError(f'the benchmark motion gives {len(data)} windows, asked for {windows}')
    train, val = (WindowSet(data.observed[part], data.future[part], data.labels[part])
                  for part in (slice(0, windows), slice(windows, windows + VALIDATION_WINDOWS)))
    settings = TrainSettings(out_dir=workdir / 'training_throughput', torch_threads=threads,
                             progress=False, device=device)
    recipe = TrainingConfig()
    with compute_threads(threads):
        rows = Trainer(meta, recipe, train, val, settings).run(epochs=2)
    return TrainingResult(num_joints, tau, horizon, recipe.batch_size, threads, windows,
                          rows[-1]['seconds'], str(inference_device(device)))
