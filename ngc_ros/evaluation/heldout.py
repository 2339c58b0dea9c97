"""Held-out prediction error of a model next to the zero- and constant-velocity baselines."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ngc_ros.data.windows import WindowSet
from ngc_ros.evaluation.predictors import BASELINES

Predict = Callable[[np.ndarray], np.ndarray]


def per_horizon_error(predicted: np.ndarray, future: np.ndarray) -> np.ndarray:
    """Mean per-joint Euclidean error at each future step, (H,), in the data's units."""
    return np.linalg.norm(predicted - future, axis=-1).mean(axis=(0, 2))


def baseline_predict(name: str, horizon: int) -> Predict:
    """A built-in baseline as a (S, tau, N, 3) -> (S, H, N, 3) function."""
    baseline = BASELINES[name]()

    def predict(observed: np.ndarray) -> np.ndarray:
        s, t, n, _ = observed.shape
        return baseline.predict(observed.reshape(s, t, n * 3), horizon).reshape(s, horizon, n, 3)

    return predict


def compare_on_windows(model_name: str, model: Predict, windows: WindowSet,
                       batch: int = 256) -> dict[str, np.ndarray]:
    """Per-horizon errors of the model and each baseline on the same windows."""
    horizon = windows.future.shape[1]
    predictors = {model_name: model, **{n: baseline_predict(n, horizon) for n in BASELINES}}
    results = {}
    for name, predict in predictors.items():
        chunks = [predict(windows.observed[i:i + batch])
                  for i in range(0, len(windows), batch)]
        results[name] = per_horizon_error(np.concatenate(chunks), windows.future)
    return results


def format_comparison(results: dict[str, np.ndarray], period_s: float, scale: float = 1000.0,
                      unit: str = 'mm') -> str:
    """A text table: one row per predictor, one column per horizon in ms."""
    horizon = len(next(iter(results.values())))
    ms = [int(round((k + 1) * period_s * 1000)) for k in range(horizon)]
    width = max(len(n) for n in results) + 2
    decimals = 1 if scale >= 100 else 3       # mm, or exp-map units of a few hundredths
    lines = [f'{"mean joint error (" + unit + ")":<{width}}' + ''.join(f'{m:>8}' for m in ms)]
    for name, errors in results.items():
        lines.append(f'{name:<{width}}' + ''.join(f'{e * scale:8.{decimals}f}' for e in errors))
    return '\n'.join(lines)
