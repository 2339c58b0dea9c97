"""float32 and int8 inference (ONNX Runtime) side by side on the held-out windows.

Every precision runs the same model on the same held-out windows:
batch-1 latency and the throughput at the replay batch size (the precisions take turns
call by call, so a load that comes and goes hits them alike), the mean joint error per
horizon and its change against float32, and the share of action labels (every frame of
every window's Viterbi path, and the newest frame) identical to float32's.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.data.windows import WindowSet
from ngc_ros.evaluation.heldout import per_horizon_error
from ngc_ros.model.precision_names import PRECISIONS
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import Percentiles, percentiles


@dataclass(frozen=True)
class PrecisionRow:
    """One precision's speed and accuracy on the held-out windows."""

    precision: str
    latency: Percentiles
    batch: int
    batched_s: float            # median seconds per call of ``batch`` windows
    errors_m: np.ndarray        # (H,) mean joint error per horizon
    same_labels: float          # share of Viterbi labels equal to float32's (all frames)
    same_newest: float          # the same for the newest frame only
    max_difference_m: float     # largest coordinate difference from float32's future


def _all_outputs(runner: ModelRunner, observed: np.ndarray, batch: int
                 ) -> tuple[np.ndarray, np.ndarray]:
    outs = [runner.infer(observed[i:i + batch]) for i in range(0, len(observed), batch)]
    return (np.concatenate([o.future for o in outs]),
            np.concatenate([o.label_path for o in outs]))


def compare_precisions(model, windows: WindowSet, batch: int, latency_samples: int,
                       batched_repeats: int, precisions: list[str] | None = None
                       ) -> list[PrecisionRow]:
    """A row per precision (default: all of them), float32 first."""
    precisions = precisions or list(PRECISIONS)
    runners = {p: ModelRunner.from_checkpoint(model, precision=p, threads=1)
               for p in precisions}
    observed = windows.observed
    with compute_threads(1):
        outputs = {p: _all_outputs(r, observed, batch) for p, r in runners.items()}
        single = {p: [] for p in precisions}
        batched = {p: [] for p in precisions}
        for i in range(latency_samples):
            window = observed[i % len(observed)][None]
            for p, runner in runners.items():
                start = time.perf_counter()
                runner.infer(window)
                single[p].append(time.perf_counter() - start)
        chunk = observed[:batch]
        for _ in range(batched_repeats):
            for p, runner in runners.items():
                start = time.perf_counter()
                runner.infer(chunk)
                batched[p].append(time.perf_counter() - start)
    future32, labels32 = outputs['float32']
    rows = []
    for p in precisions:
        future, labels = outputs[p]
        rows.append(PrecisionRow(
            p, percentiles(single[p]), len(chunk), float(np.median(batched[p])),
            per_horizon_error(future, windows.future), float((labels == labels32).mean()),
            float((labels[:, -1] == labels32[:, -1]).mean()),
            float(np.abs(future - future32).max())))
    return rows
