"""One tick of the predictor without ROS: decoded input in, publishable predictions out.

The live node runs it on whatever its inbox collected since the previous tick;
offline replay runs it on one bag message at a time. Every frame is pushed into
the core (its buffer needs each one for resampling), then one batched
inference covers every body that got an accepted frame: latest frame wins, and
the other new frames of that body are counted as skipped. Predictions with a
non-finite number are withheld and counted, never returned.

``tick`` is ``begin`` (push and prepare the step), one inference and ``end``; offline
replay calls ``begin`` for many messages, infers their windows together and ends them
in order (:func:`ngc_ros.core.predictor_core.infer_plans`).

Each warning goes to the warn hook with a reason key, the name of the diagnostics
counter it adds to (``rejected_<reason>``, ``resets_<reason>``, ``body_issue_<reason>``,
``undecodable_messages``, ``non_finite_outputs``, ``buffer_overflow_frames``,
``bodies_evicted``), so that the hook can throttle each kind of trouble on its own.
"""

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from ngc_ros.core.predictor_core import Prediction, PredictorCore, StepPlan, infer_plans
from ngc_ros.model.runner import Inference
from ngc_ros.node.diagnostics_report import NodeCounters
from ngc_ros.node.input_decoding import DecodedInput
from ngc_ros.node.latency import LatencyWindow


@dataclass
class PendingTick:
    """A tick whose frames are pushed and whose step is prepared, awaiting the network."""

    new_frames: dict[int, int]   # body id -> frames accepted in this tick
    plan: StepPlan


class PredictionPipeline:
    """The core plus the node's counters, latency window and warnings."""

    def __init__(self, core: PredictorCore, warn: Callable[[str, str], None] | None = None,
                 clock: Callable[[], float] | None = time.perf_counter) -> None:
        """``warn`` receives each warning's reason key and text (e.g. a throttled logger).

        Every warning is counted in ``counters.warnings``, whatever the hook does with it.

        ``clock`` (seconds) times each inference into ``latency``; None leaves it empty,
        for offline replay, whose output must not depend on the wall clock.
        """
        self.core = core
        self.counters = NodeCounters()
        self.latency = LatencyWindow()
        self._warn_hook = warn
        self._clock = clock

    def tick(self, inputs: Iterable[DecodedInput]) -> list[Prediction]:
        """Push every frame of ``inputs`` (oldest first); return the new finite predictions."""
        new_frames = self._push(inputs)
        if not new_frames:
            return []
        start = self._clock() if self._clock is not None else 0.0
        pending = PendingTick(new_frames, self.core.prepare(sorted(new_frames)))
        predictions = self.core.finish(pending.plan,
                                       infer_plans(self.core.runner, [pending.plan])[0])
        if self._clock is not None and any(p is not None for p in predictions):
            self.latency.add(self._clock() - start)
        return self._publishable(pending, predictions)

    def begin(self, inputs: Iterable[DecodedInput]) -> PendingTick | None:
        """``tick`` up to the network: push the frames, prepare the step (None: no new frame)."""
        new_frames = self._push(inputs)
        if not new_frames:
            return None
        return PendingTick(new_frames, self.core.prepare(sorted(new_frames)))

    def end(self, pending: PendingTick, out: Inference | None) -> list[Prediction]:
        """The rest of ``tick`` from the network's output for the pending step's windows."""
        return self._publishable(pending, self.core.finish(pending.plan, out))

    def _push(self, inputs: Iterable[DecodedInput]) -> dict[int, int]:
        """Push all frames; return {body_id: frames accepted}."""
        new_frames: dict[int, int] = {}
        for decoded in inputs:
            if decoded.undecodable is not None:
                self.counters.undecodable_messages += 1
                self._warn('undecodable_messages',
                           f'left out an input message: {decoded.undecodable}')
            for issue in decoded.issues:
                self.counters.body_issues[issue.reason] += 1
                self._warn(f'body_issue_{issue.reason}',
                           f'body-tracking input left out {issue.describe()}')
            for body_id, frame in decoded.frames:
                verdict = self.core.push(body_id, frame)
                if not verdict.accepted:
                    self._warn(f'rejected_{verdict.reason}',
                               f'rejected a frame of body {body_id}: {verdict.reason}')
                    continue
                if verdict.reset:
                    self._warn(f'resets_{verdict.reason}',
                               f'reset the buffer of body {body_id}: {verdict.reason}')
                if verdict.overflow:
                    self._warn('buffer_overflow_frames',
                               f'dropped the oldest frame of body {body_id}: its buffer is '
                               f'full (stamps closer together than '
                               f'{self.core.config.max_input_rate_hz:g} Hz allows)')
                if verdict.evicted is not None:
                    self._warn('bodies_evicted',
                               f'forgot body {verdict.evicted} to make room for body {body_id} '
                               f'(max_bodies {self.core.config.max_bodies} reached)')
                new_frames[body_id] = new_frames.get(body_id, 0) + 1
        return new_frames

    def _publishable(self, pending: PendingTick,
                     predictions: list[Prediction | None]) -> list[Prediction]:
        """Keep each finite prediction; count skipped frames and withheld predictions."""
        publishable = []
        for body_id, prediction in zip(sorted(pending.new_frames), predictions, strict=True):
            if prediction is None:  # the buffer is still filling
                continue
            self.counters.skipped_frames += pending.new_frames[body_id] - 1
            if _is_finite(prediction):
                publishable.append(prediction)
            else:
                self.counters.non_finite_outputs += 1
                self._warn('non_finite_outputs',
                           f'withheld a non-finite prediction of body {body_id}')
        return publishable

    def _warn(self, reason: str, text: str) -> None:
        """Count a warning and hand it, with its reason key, to the warn hook."""
        self.counters.warnings += 1
        if self._warn_hook is not None:
            self._warn_hook(reason, text)


def _is_finite(prediction: Prediction) -> bool:
    """Whether every published number of a prediction is finite."""
    return bool(np.isfinite(prediction.future).all() and np.isfinite(prediction.scores).all())
