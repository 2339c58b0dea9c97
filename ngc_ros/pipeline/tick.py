"""One tick of the predictor without ROS: decoded input in, publishable predictions out.

The live node runs it on whatever its inbox collected since the previous tick;
offline replay runs it on one bag message at a time. Every frame is pushed into
the core (its buffer needs each one for resampling), then one batched
inference covers every body that got an accepted frame: latest frame wins, and
the other new frames of that body are counted as skipped. Predictions with a
non-finite number are withheld and counted, never returned.

Which API to call: :meth:`PredictionPipeline.tick` (what the node calls) is
:meth:`~PredictionPipeline.begin` (push the frames, prepare the step), one inference
and :meth:`~PredictionPipeline.end`; offline replay calls ``begin`` for many messages,
infers their windows together (:meth:`~PredictionPipeline.infer`) and
ends them in order. ``PredictorCore.step`` / ``step_many`` are the bare core's one-shot
equivalent, without counters, warnings or latency, for scripts, benchmarks and tests.

Each warning goes to the warn hook with a reason key, the name of the diagnostics
counter it adds to (``rejected_<reason>``, ``resets_<reason>``, ``body_issue_<reason>``,
``undecodable_messages``, ``messages_over_cap``, ``non_finite_outputs``,
``buffer_overflow_frames``, ``bodies_evicted``, ``interleaved_sources``), so that the
hook can throttle each kind of trouble on its own
(:class:`ngc_ros.pipeline.throttled_log.ThrottledWarnings`). One more is given once, at
start-up, for a checkpoint without calibrated bounds (``bounds_uncalibrated``: the bounds
topic stays silent; ``train --calibrate`` adds them).
"""

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from msg_adapters.stamps import MAX_STAMP_NS
from ngc_ros.core.predictor_core import (
    CoreConfig,
    Prediction,
    PredictorCore,
    StepPlan,
    infer_plans,
)
from ngc_ros.model.runner import Inference, ModelRunner
from ngc_ros.pipeline.diagnostics import LatencyWindow, PipelineCounters, PipelineState
from ngc_ros.pipeline.inputs import DecodedInput
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError


def build_core(params: PredictorParameters) -> PredictorCore:
    """Load the checkpoint, check it against the parameters and return the core.

    Every way the configuration can fail to fit (unreadable checkpoint, tau or horizon
    that differ from the checkpoint's, unknown input layout, unmappable joints) becomes
    one StartupError whose message names the values involved.
    """
    model = params.model_path or 'the embedded default model'
    try:
        runner = ModelRunner.from_checkpoint(params.model_path or None,
                                             precision=params.precision, device=params.device,
                                             threads=params.inference_threads)
        runner.meta.check_matches(tau=params.tau, horizon=params.horizon)
        return PredictorCore(runner, CoreConfig(
            max_gap_s=params.max_gap_s, input_layout=params.input_layout or None,
            joint_aliases=params.alias_map() or None, up_axis=params.up_axis,
            handedness=params.handedness,
            max_abs_coord_m=params.max_abs_coord_m, max_stamp_ns=MAX_STAMP_NS,
            label_dwell_s=params.label_dwell_s,
            label_evidence_power=params.label_evidence_power,
            label_sure_above=params.label_sure_above,
            label_sure_dwell_s=params.label_sure_dwell_s,
            label_travel_speed=params.label_travel_speed,
            label_unknown_below=_unknown_below(params), label_set=params.label_set,
            online_blend=params.online_blend, blend_half_life_s=params.blend_half_life_s,
            bound_coverage=params.bound_coverage,
            bound_adaptation_rate=params.bound_adaptation_rate,
            bound_pooled_rate=params.bound_pooled_rate))
    except ValueError as error:  # CheckpointError, CheckpointMismatch, LayoutError
        raise StartupError(f'cannot use {model}: {error}') from error


def _unknown_below(params: PredictorParameters) -> float | None:
    """The core's ``label_unknown_below``: None (the checkpoint's) for a negative value."""
    return None if params.label_unknown_below < 0 else params.label_unknown_below


@dataclass
class PendingTick:
    """A tick whose frames are pushed and whose step is prepared, awaiting the network."""

    new_frames: dict[int, int]   # body id -> frames accepted in this tick
    plan: StepPlan
    #: The clock when the step was prepared (None without a clock): latency runs from here.
    prepared_s: float | None = None


class PredictionPipeline:
    """The core plus the counters, latency window and warnings the diagnostics report."""

    def __init__(self, core: PredictorCore, warn: Callable[[str, str], None] | None = None,
                 clock: Callable[[], float] | None = time.perf_counter) -> None:
        """``warn`` receives each warning's reason key and text (e.g. a throttled logger).

        Every warning is counted in ``counters.warnings``, whatever the hook does with it.

        ``clock`` (seconds) times each inference into ``latency``; None leaves it empty,
        for offline replay, whose output must not depend on the wall clock.
        """
        self.core = core
        self.counters = PipelineCounters()
        self.latency = LatencyWindow()
        self._warn_hook = warn
        self._clock = clock
        if core.offline_bounds is None:
            self._warn('bounds_uncalibrated',
                       'the checkpoint has no calibrated prediction bounds: no bounds are '
                       'published (train --calibrate CHECKPOINT calibrates them)')

    def tick(self, inputs: Iterable[DecodedInput]) -> list[Prediction]:
        """Push every frame of ``inputs`` (oldest first); return the new finite predictions."""
        pending = self.begin(inputs)
        if pending is None:
            return []
        return self.end(pending, self.infer([pending])[0])

    def infer(self, pendings: list[PendingTick], batch_size: int | None = None
              ) -> list[Inference | None]:
        """One network pass over the windows of ``pendings`` (``batch_size`` windows a call
        at most; None: all at once): one output per pending tick, in order, for ``end``."""
        return infer_plans(self.core.runner, [pending.plan for pending in pendings], batch_size)

    def begin(self, inputs: Iterable[DecodedInput]) -> PendingTick | None:
        """``tick`` up to the network: push the frames, prepare the step (None: no new frame)."""
        new_frames = self._push(inputs)
        if not new_frames:
            return None
        prepared_s = self._clock() if self._clock is not None else None
        return PendingTick(new_frames, self.core.prepare(sorted(new_frames)), prepared_s)

    def end(self, pending: PendingTick, out: Inference | None) -> list[Prediction]:
        """The rest of ``tick`` from the network's output for the pending step's windows.

        With a clock, a step that predicted adds its time since ``begin`` prepared it to
        ``latency``. It counts only inferences, label changes and ``unknown`` labels, the
        bounds' scored and missed joints, skipped frames and withheld non-finite outputs
        (with their warnings): offline replay's deferred reports rely on it
        (``deferred_state`` in the bags layer).
        """
        predictions = self.core.finish(pending.plan, out)
        if pending.prepared_s is not None and any(p is not None for p in predictions):
            self.latency.add(self._clock() - pending.prepared_s)
        return self._publishable(pending, predictions)

    def retune(self, params: PredictorParameters) -> None:
        """Apply the runtime-settable parameters the core reads (the ``label_*`` ones) from
        ``params``, validated by the schema; between ticks only."""
        self.core.retune_labels(params.label_dwell_s, params.label_evidence_power,
                                _unknown_below(params), params.label_sure_above,
                                params.label_sure_dwell_s, params.label_travel_speed)

    def state(self) -> PipelineState:
        """What a diagnostics report reads now (live counters, not copies)."""
        return PipelineState.of(self.core, self.counters)

    def _push(self, inputs: Iterable[DecodedInput]) -> dict[int, int]:
        """Push all frames; return {body_id: frames accepted}."""
        new_frames: dict[int, int] = {}
        for decoded in inputs:
            if decoded.undecodable is not None:
                self.counters.undecodable_messages += 1
                self._warn('undecodable_messages',
                           f'left out an input message: {decoded.undecodable}')
            if decoded.markers_over_cap:
                self.counters.messages_over_cap += 1
                self.counters.markers_over_cap += decoded.markers_over_cap
                self._warn('messages_over_cap',
                           f'left {decoded.markers_over_cap} markers of an input message '
                           'unread: bodies beyond max_bodies_per_message')
            for issue in decoded.issues:
                self.counters.body_issues[issue.reason] += 1
                self._warn(f'body_issue_{issue.reason}',
                           f'body-tracking input left out {issue.describe()}')
            for body_id, frame in decoded.frames:
                verdict = self.core.push(body_id, frame)
                if verdict.interleaved:
                    self._warn('interleaved_sources',
                               f'the frames of body {body_id} look like two publishers on '
                               'one topic: many arrive behind newer ones (dropped) or reset '
                               'its buffer; check the topic for a second source')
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
    return bool(np.isfinite(prediction.future).all() and np.isfinite(prediction.scores).all()
                and (prediction.bounds is None or np.isfinite(prediction.bounds).all()))
