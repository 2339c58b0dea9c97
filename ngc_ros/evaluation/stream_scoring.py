"""A recording streamed through the inference core, scored as a user scores a bag.

Every frame of a stamped recording is pushed into a :class:`PredictorCore` (the node's
and offline replay's core: resampling, body frame, the label filter over ticks) and a
tick follows each frame. Each prediction is then scored against the recording's own
later frames, interpolated at the prediction's stamps: what a user replaying the bag
sees, tracker noise included. Zero velocity (the newest resampled frame held) and
constant velocity (its last step continued) are scored on the same ticks. The
published labels give the share of each class and the label changes per minute, and the
published bounds how often the joints lay within them, with the checkpoint's radii alone
and as the core kept them online (:mod:`ngc_ros.evaluation.bound_coverage`).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, Frame, Prediction, PredictorCore, infer_plans
from ngc_ros.data.taxonomy import UNKNOWN
from ngc_ros.evaluation.bound_coverage import BoundCoverage, BoundTally

#: Ticks per network call (the windows of consecutive ticks, as batched replay runs them).
BATCH = 32
#: A target instant is scored only between recorded frames at most this far apart: a
#: lost frame or two is interpolated over, a real gap is not.
MAX_TARGET_GAP_S = 0.1
#: 'NGC' is what the node publishes (with the online blend), 'network alone' the network's
#: own future on the same ticks.
PREDICTORS = ('NGC', 'network alone', 'zero-velocity', 'constant-velocity')
#: Stamps start here (the core refuses stamp zero): 1 s, in nanoseconds.
START_NS = 1_000_000_000


@dataclass(frozen=True)
class StreamScore:
    """Per-horizon mean joint errors (m) on one recording, with its published labels."""

    name: str
    errors: dict[str, np.ndarray]       # predictor -> (H,)
    scored: np.ndarray                  # (H,) ticks scored per horizon
    labels: tuple[str, ...]             # published label per tick
    duration_s: float
    stamps_s: tuple[float, ...] = ()    # each tick's stamp, on the recording's clock
    bounds: BoundCoverage | None = None  # how the bounds held (None: the model has none)

    @property
    def label_changes_per_minute(self) -> float:
        """How often the published label changed, per minute of recording."""
        return 60.0 * label_changes(self.labels) / max(self.duration_s, 1e-9)

    @property
    def first_label_s(self) -> float | None:
        """Seconds from the first tick to the first one labelled other than ``unknown``
        (None: never): how long the filter took to name what the person does."""
        first = next((k for k, label in enumerate(self.labels) if label != UNKNOWN), None)
        if first is None or not self.stamps_s:
            return None
        return self.stamps_s[first] - self.stamps_s[0]

    @property
    def changes_after_first_label_per_minute(self) -> float | None:
        """Label changes after the first label other than ``unknown``, per minute of the
        recording after it (None: never labelled): the flicker, without the one change
        out of ``unknown`` while the filter gathers its first evidence."""
        first = next((k for k, label in enumerate(self.labels) if label != UNKNOWN), None)
        if first is None or not self.stamps_s:
            return None
        remaining_s = self.stamps_s[-1] - self.stamps_s[first]
        return 60.0 * label_changes(self.labels[first:]) / max(remaining_s, 1e-9)

    def label_shares(self) -> dict[str, float]:
        """Share of the ticks of each published label, largest first."""
        counts = Counter(self.labels)
        return {label: n / len(self.labels) for label, n in counts.most_common()}

    def record(self) -> dict[str, Any]:
        """JSON-ready form (errors in metres)."""
        return {'name': self.name, 'errors': {k: v.tolist() for k, v in self.errors.items()},
                'scored': self.scored.tolist(), 'duration_s': self.duration_s,
                'ticks': len(self.labels), 'label_shares': self.label_shares(),
                'label_changes_per_minute': self.label_changes_per_minute,
                'first_label_s': self.first_label_s,
                'changes_after_first_label_per_minute':
                    self.changes_after_first_label_per_minute,
                'bounds': None if self.bounds is None else self.bounds.record()}


def _or_never(value: float | None) -> str:
    """A table cell: ``value`` to one decimal, or 'never' (no label other than unknown)."""
    return 'never' if value is None else f'{value:.1f}'


def label_changes(labels: tuple[str, ...]) -> int:
    """How many ticks publish a label other than the tick before."""
    return sum(a != b for a, b in zip(labels, labels[1:], strict=False))


def pooled_errors(scores: list[StreamScore]) -> dict[str, np.ndarray]:
    """Per predictor the mean joint error per horizon (m) over every scored tick of
    ``scores`` (each stream weighted by its scored ticks)."""
    scored = sum(s.scored for s in scores)
    return {name: sum(s.errors[name] * s.scored for s in scores) / np.maximum(scored, 1)
            for name in scores[0].errors}


def stream_predictions(core: PredictorCore, stamps_s: np.ndarray, frames: np.ndarray,
                       frame_id: str = 'sensor') -> list[Prediction]:
    """One tick per frame of ``frames (T, M, 3)`` at ``stamps_s``; the ticks that predicted.

    Ticks are prepared in order and inferred :data:`BATCH` at a time, then finished in
    order, so the label filter sees them as the live node would.
    """
    predictions: list[Prediction] = []
    plans = []

    def flush() -> None:
        for plan, out in zip(plans, infer_plans(core.runner, plans), strict=True):
            predictions.extend(p for p in core.finish(plan, out) if p is not None)
        plans.clear()

    for stamp, joints in zip(stamps_s, frames, strict=True):
        core.push(0, Frame(START_NS + int(round(stamp * 1e9)), joints, frame_id))
        plans.append(core.prepare([0]))
        if len(plans) == BATCH:
            flush()
    flush()
    return predictions


def targets_at(stamps_s: np.ndarray, frames: np.ndarray, times_s: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """The recording interpolated at ``times_s``, and which instants are scoreable."""
    upper = np.searchsorted(stamps_s, times_s, side='left')
    ok = (upper > 0) & (upper < len(stamps_s))
    upper = np.clip(upper, 1, len(stamps_s) - 1)
    lower = upper - 1
    span = stamps_s[upper] - stamps_s[lower]
    ok &= span <= MAX_TARGET_GAP_S
    weight = np.where(span > 0, (times_s - stamps_s[lower]) / np.maximum(span, 1e-12), 0.0)
    exact = np.isclose(times_s, stamps_s[upper])
    weight = np.where(exact, 1.0, weight)
    values = (frames[lower] * (1 - weight)[:, None, None] + frames[upper] * weight[:, None, None])
    return values, ok


def prediction_target(prediction: Prediction, stamps_s: np.ndarray, truth: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Where the recording (``truth (T, N, 3)`` on the model's joints at ``stamps_s``) has
    the joints at a streamed prediction's future stamps (H, N, 3), and which are scoreable."""
    return targets_at(stamps_s, truth, (prediction.future_stamps_ns - START_NS) * 1e-9)


def score_stream(name: str, runner: Any, stamps_s: np.ndarray, frames: np.ndarray,
                 layout: str, up_axis: str = 'z', handedness: str = 'right',
                 max_gap_s: float = 0.5) -> StreamScore:
    """Stream ``frames (T, M, 3)`` of ``layout`` through a fresh core and score every tick."""
    stamps_s = np.asarray(stamps_s, dtype=np.float64)
    meta = runner.meta
    core = PredictorCore(runner, CoreConfig(max_gap_s=max_gap_s, input_layout=layout,
                                            up_axis=up_axis, handedness=handedness))
    predictions = stream_predictions(core, stamps_s, frames)
    truth = core.model_joints(frames)
    horizon = meta.horizon
    sums = {name_: np.zeros(horizon) for name_ in PREDICTORS}
    scored = np.zeros(horizon, dtype=np.int64)
    steps = np.arange(1, horizon + 1)[:, None, None]
    tally = (None if core.offline_bounds is None
             else BoundTally(core.offline_bounds, core.config.bound_coverage,
                             spread=meta.bound_spread))
    for prediction in predictions:
        target, ok = prediction_target(prediction, stamps_s, truth)
        if tally is not None:
            tally.add(prediction, target, ok, (prediction.stamp_ns - START_NS) * 1e-9
                      - float(stamps_s[0]))
        last = prediction.observed[-1]
        network = (prediction.future if prediction.network_future is None
                   else prediction.network_future)
        guesses = {'NGC': prediction.future, 'network alone': network,
                   'zero-velocity': np.broadcast_to(last, prediction.future.shape),
                   'constant-velocity': last + steps * (last - prediction.observed[-2])}
        for name_, guess in guesses.items():
            error = np.linalg.norm(guess - target, axis=-1).mean(axis=-1)
            sums[name_] += np.where(ok, error, 0.0)
        scored += ok
    errors = {k: v / np.maximum(scored, 1) for k, v in sums.items()}
    return StreamScore(name, errors, scored, tuple(p.label for p in predictions),
                       float(stamps_s[-1] - stamps_s[0]),
                       tuple((p.stamp_ns - START_NS) * 1e-9 for p in predictions),
                       None if tally is None else tally.coverage())


def format_stream_scores(scores: list[StreamScore], period_s: float,
                         horizons_ms: tuple[int, ...] = (40, 80, 160, 280, 400)) -> str:
    """Markdown: per recording and predictor the error (mm) at ``horizons_ms``, with labels."""
    steps = [int(round(ms / 1000 / period_s)) - 1 for ms in horizons_ms]
    lines = ['| recording | predictor | ' + ' | '.join(f'{m} ms' for m in horizons_ms)
             + ' | NGC / zero velocity | labels (share of ticks) | changes / min | first '
               'label after (s) | changes / min after it |',
             '|---|---|' + '---:|' * len(horizons_ms) + '---:|---|---:|---:|---:|']
    for score in scores:
        ratio = score.errors['NGC'][steps] / np.maximum(score.errors['zero-velocity'][steps],
                                                        1e-12)
        shares = ', '.join(f'{label} {100 * share:.0f} %'
                           for label, share in list(score.label_shares().items())[:3])
        for name in PREDICTORS:
            cells = ' | '.join(f'{1000 * score.errors[name][k]:.1f}' for k in steps)
            extra = (f' | {ratio.min():.2f}-{ratio.max():.2f} | {shares} | '
                     f'{score.label_changes_per_minute:.1f} | {_or_never(score.first_label_s)} '
                     f'| {_or_never(score.changes_after_first_label_per_minute)} |'
                     if name == 'NGC' else ' | | | | | |')
            lines.append(f'| {score.name} | {name} | {cells}{extra}')
    return '\n'.join(lines) + '\n'
