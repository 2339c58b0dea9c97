"""Session 22's A/B of the CRF's decoding: numpy after the graph (before) or inside it (now).

    .venv/bin/python docs/runs/crf_in_graph_ab.py > docs/runs/crf_in_graph_ab.txt

Before, the runner's ONNX graph returned the future and the CRF emissions and a numpy copy
of the CRF's recursions (``ngc_ros/model/crf_decoder.py``, read here from git at
a9e7fb4) decoded them; now the graph holds the torch CRF's own Viterbi and forward
recursions. Both run in one process on the bench's random-init default shape (N 25,
tau 10, H 10, one thread), in 12 alternating rounds of 150 core ticks (push + step at
30 Hz stamps) and 300 calls of ``infer`` on one window, so that the machine's drift
touches both alike. Prints the medians over the rounds, and the two ways' paths and
scores compared on one window.
"""
from __future__ import annotations

import importlib.util
import io
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ngc_ros.bench.core_ticks import STAGES, measure_ticks
from ngc_ros.bench.shapes import bench_checkpoint, skeleton_motion
from ngc_ros.core.predictor_core import PredictorCore
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.onnx_graph import _InCallerUnits
from ngc_ros.model.onnx_session import OnnxNetwork
from ngc_ros.model.runner import Inference, ModelRunner

BEFORE = 'a9e7fb4'
REPO = Path(__file__).resolve().parents[2]
ROUNDS, TICKS, CALLS = 12, 150, 300


def old_decoder_class() -> type:
    """``CRFDecoder`` as it was at :data:`BEFORE`."""
    source = subprocess.run(['git', 'show', f'{BEFORE}:ngc_ros/model/crf_decoder.py'],
                            cwd=REPO, check=True, capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / 'old_crf_decoder.py'
    path.write_text(source)
    spec = importlib.util.spec_from_file_location('old_crf_decoder', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.CRFDecoder


class _FutureAndEmissions(nn.Module):
    """The graph as it was: future and emissions only."""

    def __init__(self, wrapped: _InCallerUnits) -> None:
        super().__init__()
        self.wrapped = wrapped

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        w = self.wrapped
        out = w.model((x - w.mean) / w.std)
        return out.future * w.std + w.mean, out.emissions


def before(runner: ModelRunner) -> ModelRunner:
    """``runner`` with its infer() replaced by the old graph and the numpy decoder."""
    wrapped = _InCallerUnits(runner.model, runner.meta.norm_mean, runner.meta.norm_std)
    buffer = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter('ignore')
        torch.onnx.export(_FutureAndEmissions(wrapped).eval(), (torch.zeros(2, 10, 25, 3),),
                          buffer, dynamo=False, opset_version=17,
                          input_names=['observed'], output_names=['future', 'emissions'],
                          dynamic_axes={n: {0: 'batch'}
                                        for n in ('observed', 'future', 'emissions')})
    session = OnnxNetwork(buffer.getvalue(), 1).session
    decoder = old_decoder_class()(runner.model.action_decoder.crf)

    def infer(observed: np.ndarray, recognise: bool = True) -> Inference:
        future, emissions = session.run(['future', 'emissions'],
                                        {'observed': runner._windows(observed)})
        return Inference(future.astype(np.float64), *decoder.decode(emissions))

    runner.infer = infer
    return runner


def main() -> None:
    checkpoint = bench_checkpoint(Path(tempfile.mkdtemp()) / 'bench.pt', 25, 10, 10)
    runners = {'numpy CRF after the graph (before)': before(
                   ModelRunner.from_checkpoint(checkpoint, threads=1)),
               'CRF inside the graph (now)': ModelRunner.from_checkpoint(checkpoint, threads=1)}
    x = np.random.default_rng(0).normal(scale=0.1, size=(1, 10, 25, 3)).astype(np.float32)
    (a, b) = (r.infer(x) for r in runners.values())
    print(f'# one window: paths equal {np.array_equal(a.label_path, b.label_path)}, '
          f'largest score difference {np.abs(a.scores - b.scores).max():.1e}')
    cores = {name: PredictorCore(r) for name, r in runners.items()}
    ticks: dict[str, list] = {name: [] for name in runners}
    calls: dict[str, list] = {name: [] for name in runners}
    motion = skeleton_motion(25, 30.0)
    with compute_threads(1):
        for round_ in range(ROUNDS):
            for name in (list(runners) if round_ % 2 else list(runners)[::-1]):
                times = measure_ticks(cores[name], motion, TICKS, 10, 60.0)
                ticks[name].append((times.wall.p50_ms, times.wall.p99_ms, times.cpu_p50_ms,
                                    *times.stage_p50_ms.values()))
                spent = []
                for _ in range(CALLS):
                    start = time.perf_counter()
                    runners[name].infer(x)
                    spent.append(time.perf_counter() - start)
                calls[name].append(1e3 * float(np.median(spent)))
    print(f'# {sys.argv[0]}, {ROUNDS} alternating rounds; medians over the rounds (ms)')
    print('| way | tick p50 | tick p99 | tick CPU p50 | by stage, p50: ' + ' / '.join(STAGES)
          + ' | infer alone p50 |')
    print('|---|---:|---:|---:|---:|---:|')
    for name in runners:
        t = np.median(np.array(ticks[name]), axis=0)
        stages = ' / '.join(f'{ms:.3f}' for ms in t[3:])
        print(f'| {name} | {t[0]:.3f} | {t[1]:.3f} | {t[2]:.3f} | {stages} | '
              f'{np.median(calls[name]):.3f} |')


if __name__ == '__main__':
    main()
