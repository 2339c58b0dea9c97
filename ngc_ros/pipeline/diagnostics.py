"""The predictor's periodic DiagnosticStatus: rates, latency and every counter of trouble.

The node publishes it on the steady clock; offline replay writes it on bag time, without
the wall-clock latency. Latency percentiles are computed here (:func:`percentiles`) for
the diagnostics and for ``bench`` alike, so both report the same statistic.

Values (all strings, as diagnostics carry them): ``input_rate_hz``,
``messages_received``, ``frames_accepted``, ``inferences``,
``inference_latency_p50_ms`` / ``_p99_ms`` ('n/a' before the first inference),
``rejected_<reason>`` per core reject reason (``rejected_stamp_late`` and
``rejected_stamp_repeat``: frames dropped for a stamp out of order by at most
``max_gap_s``), ``resets_<reason>`` per reset reason and ``resets`` in total,
``interleaved_sources`` (times a body's frames began to look like two publishers on one
topic, :mod:`ngc_ros.core.interleaving`), ``skipped_frames`` (accepted frames that got no
inference of their own because a newer one of the same body won),
``body_issue_<reason>`` per body-tracking issue, ``undecodable_messages`` (input
bytes that were no message of the input type), ``non_finite_outputs``
(predictions withheld because they were not finite), ``buffer_overflow_frames``
(frames dropped from a full buffer: stamps denser than the highest plausible input
rate), ``bodies_evicted`` (bodies forgotten to make room for a new one),
``internal_errors`` (ticks that failed with an unexpected exception),
``messages_over_cap`` / ``markers_over_cap`` (body-tracking messages read only up to their
``max_bodies_per_message``-th body, and the markers left unread), ``inbox_dropped_messages``
(the live node's: messages dropped from its bounded inbox because no tick took them in
time), ``input_handling_p50_ms`` / ``_p99_ms`` / ``_max_ms`` (the live node's: the time to
decode one input message on the executor thread, beside the inference latency; 'n/a'
offline and before the first message),
``label_changes`` (ticks whose published action label differs from the body's previous
one: how often a controller would have been told to re-plan), ``unknown_labels`` (ticks
that published ``unknown``), ``bound_coverage_target`` (the bounds' stated coverage, 'n/a'
for a checkpoint without bounds) and ``bound_coverage_<ms>ms`` per horizon step (the
running coverage since start-up: the share of the joints scored against their future,
every body's, that lay within their published bound; 'n/a' before the first is scored),
``warnings`` and ``buffer_fill_body_<id>`` (0..1) per body.
The level is ERROR when a tick failed since the previous report, WARN when any frame
was rejected, a buffer reset or overflowed, a body or a message left out, an output
withheld, or while the frames of a body interleave two sources (the message names the
bodies), else OK.
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from msg_adapters.body_tracking import BODY_ISSUE_REASONS
from msg_adapters.diagnostics import ERROR, OK, WARN, diagnostic_status
from msg_adapters.topics import DiagnosticStatus
from ngc_ros.core.predictor_core import REJECT_REASONS, RESET_REASONS, CoreStats, PredictorCore


@dataclass(frozen=True)
class Percentiles:
    """p50 / p99 / max of ``count`` samples, in milliseconds."""

    p50_ms: float
    p99_ms: float
    max_ms: float
    count: int

    def cells(self) -> list[str]:
        """The three figures as table cells."""
        return [f'{v:.2f}' for v in (self.p50_ms, self.p99_ms, self.max_ms)]


def percentiles(samples_s: Sequence[float] | np.ndarray) -> Percentiles:
    """Summarise durations given in seconds (at least one)."""
    ms = np.asarray(samples_s, dtype=np.float64) * 1e3
    if ms.size == 0:
        raise ValueError('no samples to summarise')
    return Percentiles(float(np.median(ms)), float(np.percentile(ms, 99)), float(ms.max()),
                       int(ms.size))


class LatencyWindow:
    """The most recent ``size`` inference latencies, for the diagnostics' percentiles."""

    def __init__(self, size: int = 500) -> None:
        self._seconds: deque[float] = deque(maxlen=size)

    def add(self, seconds: float) -> None:
        """Record one measured latency."""
        self._seconds.append(seconds)

    def percentiles(self) -> Percentiles | None:
        """The window's percentiles, None before the first sample."""
        return percentiles(self._seconds) if self._seconds else None


@dataclass(frozen=True)
class InboxStats:
    """The live node's input side: messages dropped from its bounded inbox since start-up
    and the recent times one input message took to handle (None before the first)."""

    dropped_messages: int = 0
    handling: Percentiles | None = None


@dataclass
class PipelineCounters:
    """Counters kept by the pipeline (the core keeps its own in ``core.stats``)."""

    skipped_frames: int = 0
    body_issues: Counter = field(default_factory=Counter)
    undecodable_messages: int = 0
    #: Body-tracking messages cut at max_bodies_per_message, and the markers left unread.
    messages_over_cap: int = 0
    markers_over_cap: int = 0
    non_finite_outputs: int = 0
    #: Ticks that raised an unexpected exception (caught; the tick's bodies were reset).
    internal_errors: int = 0
    warnings: int = 0


@dataclass
class PipelineState:
    """What one diagnostics report reads: the core's and the pipeline's counters, the
    fills, the bodies whose frames interleave two sources."""

    stats: CoreStats
    counters: PipelineCounters
    #: Body id -> how much of its observation window is buffered (0..1).
    fills: dict[int, float]
    #: Bodies whose recent frames look like two publishers on one topic.
    interleaved: tuple[int, ...] = ()
    #: The horizon steps' times (ms) and the bounds' stated coverage (None: no bounds).
    horizon_ms: tuple[int, ...] = ()
    bound_target: float | None = None

    @classmethod
    def of(cls, core: PredictorCore, counters: PipelineCounters) -> PipelineState:
        """The live state (the counters themselves, not copies) with the fills and the
        interleaved bodies as of now."""
        return cls(core.stats, counters, {body: core.fill(body) for body in core.bodies()},
                   tuple(core.interleaved_bodies()),
                   tuple(round(1000 * (k + 1) * core.dt_s) for k in range(core.horizon)),
                   None if core.offline_bounds is None else core.config.bound_coverage)


class DiagnosticsReporter:
    """Builds one status per call, with rates and levels relative to the previous call."""

    def __init__(self, name: str, hardware_id: str, start_s: float) -> None:
        self._name = name
        self._hardware_id = hardware_id
        self._previous_s = start_s
        self._previous_messages = 0
        self._previous_troubles = 0
        self._previous_errors = 0

    def report(self, now_s: float, messages_received: int, state: PipelineState,
               latency: LatencyWindow, inbox: InboxStats = InboxStats()) -> DiagnosticStatus:
        """Return the status at monotonic time ``now_s`` (seconds); ``inbox``: the live
        node's input side (offline replay has none)."""
        stats, counters = state.stats, state.counters
        elapsed = max(now_s - self._previous_s, 1e-9)
        rate_hz = (messages_received - self._previous_messages) / elapsed
        troubles = (sum(stats.rejected.values()) + sum(stats.resets.values())
                    + sum(counters.body_issues.values()) + counters.undecodable_messages
                    + counters.non_finite_outputs + stats.overflow_frames
                    + stats.evicted_bodies + stats.interleaved_sources
                    + counters.messages_over_cap + inbox.dropped_messages)
        new_troubles = troubles - self._previous_troubles
        new_errors = counters.internal_errors - self._previous_errors
        self._previous_s, self._previous_messages = now_s, messages_received
        self._previous_troubles, self._previous_errors = troubles, counters.internal_errors
        summary = latency.percentiles()
        values = {
            'input_rate_hz': f'{rate_hz:.2f}',
            'messages_received': messages_received,
            'frames_accepted': stats.accepted,
            'inferences': stats.inferences,
            'inference_latency_p50_ms': 'n/a' if summary is None else f'{summary.p50_ms:.2f}',
            'inference_latency_p99_ms': 'n/a' if summary is None else f'{summary.p99_ms:.2f}',
            **_handling_values(inbox.handling),
            **{f'rejected_{reason}': stats.rejected[reason] for reason in REJECT_REASONS},
            **{f'resets_{reason}': stats.resets[reason] for reason in RESET_REASONS},
            'resets': sum(stats.resets.values()),
            'interleaved_sources': stats.interleaved_sources,
            'skipped_frames': counters.skipped_frames,
            **{f'body_issue_{reason}': counters.body_issues[reason]
               for reason in BODY_ISSUE_REASONS},
            'undecodable_messages': counters.undecodable_messages,
            'non_finite_outputs': counters.non_finite_outputs,
            'buffer_overflow_frames': stats.overflow_frames,
            'bodies_evicted': stats.evicted_bodies,
            'internal_errors': counters.internal_errors,
            'messages_over_cap': counters.messages_over_cap,
            'markers_over_cap': counters.markers_over_cap,
            'inbox_dropped_messages': inbox.dropped_messages,
            'label_changes': stats.label_changes,
            'unknown_labels': stats.unknown_labels,
            **_bound_values(state),
            'warnings': counters.warnings,
            **{f'buffer_fill_body_{body}': f'{fill:.2f}' for body, fill in state.fills.items()},
        }
        if new_errors:
            level, message = ERROR, (f'{new_errors} ticks failed since the last report '
                                     '(internal error, see the log)')
        elif new_troubles or state.interleaved:
            level, message = WARN, f'{new_troubles} input problems since the last report'
            if state.interleaved:
                message += (f'; two publishers on the input topic? the frames of body '
                            f'{", ".join(map(str, state.interleaved))} interleave')
        elif messages_received == 0:
            level, message = OK, 'waiting for input'
        else:
            level, message = OK, 'ok'
        return diagnostic_status(self._name, self._hardware_id, level, message, values)



def _bound_values(state: PipelineState) -> dict[str, str]:
    """The bounds' target and running coverage per horizon step ('n/a' where unknown)."""
    target = 'n/a' if state.bound_target is None else f'{state.bound_target:g}'
    scored, missed = state.stats.bound_scored, state.stats.bound_missed
    return {'bound_coverage_target': target,
            **{f'bound_coverage_{ms}ms': 'n/a' if not scored[k]
               else f'{1.0 - missed[k] / scored[k]:.3f}'
               for k, ms in enumerate(state.horizon_ms)}}


def _handling_values(handling: Percentiles | None) -> dict[str, str]:
    """The input handling time's diagnostics values ('n/a' without a sample)."""
    figures = (None,) * 3 if handling is None else (handling.p50_ms, handling.p99_ms,
                                                     handling.max_ms)
    return {f'input_handling_{name}_ms': 'n/a' if value is None else f'{value:.2f}'
            for name, value in zip(('p50', 'p99', 'max'), figures, strict=True)}
