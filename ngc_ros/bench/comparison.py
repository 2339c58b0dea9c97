"""NGC side by side with the classic baselines on the held-out real CMU clips.

Every predictor gets the same held-out windows (the last 25 % of each clip, in the body
frame) for the mean joint error at each horizon, and the same single windows for its
batch-1 inference latency (NGC's includes the action recognition and CRF decoding it
runs on every tick; the others only predict motion).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.evaluation.heldout import baseline_predict, compare_on_windows
from ngc_ros.model.runner import ModelRunner
from ngc_ros.model.seq2seq_baseline import Seq2SeqPredictor
from ngc_ros.pipeline.diagnostics import Percentiles, percentiles
from ngc_ros.training.data_sources import TrainingData

NGC_NAME = 'NGC'
SEQ2SEQ_NAME = 'residual GRU seq2seq'


@dataclass(frozen=True)
class PredictorRow:
    """One predictor: size, batch-1 latency and held-out error per horizon (metres)."""

    name: str
    parameters: int
    latency: Percentiles
    errors_m: np.ndarray


def batch1_latency(run: Callable[[np.ndarray], object], windows: np.ndarray,
                   samples: int) -> Percentiles:
    """Wall time of ``run`` on single windows (1, tau, N, 3), cycling through ``windows``."""
    run(windows[:1])
    times = []
    for i in range(samples):
        window = windows[i % len(windows)][None]
        start = time.perf_counter()
        run(window)
        times.append(time.perf_counter() - start)
    return percentiles(times)


def compare_predictors(runner: ModelRunner, seq2seq: Seq2SeqPredictor, data: TrainingData,
                       latency_samples: int) -> list[PredictorRow]:
    """Rows for NGC, the GRU baseline and the zero- and constant-velocity baselines."""
    horizon = runner.meta.horizon
    val = data.val
    errors = compare_on_windows(NGC_NAME, runner.predict, val)
    errors.update(compare_on_windows(SEQ2SEQ_NAME, seq2seq.predict, val))
    runs: dict[str, tuple[Callable[[np.ndarray], object], int]] = {
        NGC_NAME: (runner.infer, sum(p.numel() for p in runner.model.parameters())),
        SEQ2SEQ_NAME: (seq2seq.predict, sum(p.numel() for p in seq2seq.model.parameters())),
    }
    runs.update({name: (baseline_predict(name, horizon), 0)
                 for name in errors if name not in runs})
    with compute_threads(1):
        return [PredictorRow(name, parameters, batch1_latency(run, val.observed, latency_samples),
                             errors[name]) for name, (run, parameters) in runs.items()]
