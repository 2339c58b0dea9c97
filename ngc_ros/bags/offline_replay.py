"""Offline replay: the predictor's pipeline driven by a bag, on bag time, into a new bag.

The parameters come from a ROS 2 params file through the node's own schema
(`load_parameters`: the values the node would run with). Each input message is decoded
by the pipeline's input decoder and run through the same `PredictionPipeline` tick as
the node's, around the same `PredictorCore` built from the same parameters; every
prediction becomes the node's output messages (`PredictionOutputs`: the same bytes on
the same topics per body), logged at the input message's bag time. Diagnostics follow
the node's periodic report on bag time, without the wall-clock latency figures, so that
the output bag is a pure function of the input bag, the model and the parameters: the
arithmetic runs on a fixed number of threads (`inference_threads`, or 1 for 0; the
counts are restored afterwards). The pipeline's warnings are printed to stderr,
throttled per reason on bag time as the node throttles them on its clock.

One input message is one tick (as the node's `every_frame` mode when it keeps up), so a
bag replayed here and played to a live node that keeps up give the same predictions.
A message whose payload does not deserialise is counted in the summary, warned about
(throttled on bag time) and skipped; on the input topic it also counts, as in the node,
as a received message and in the diagnostics' ``undecodable_messages``.

Batching: each message's tick is begun at once (frames pushed, window prepared), and
the windows of up to ``batch_size`` ticks run through the network in one call before
the ticks are ended and their outputs written, in message order. Pending ticks are
also completed before each diagnostics report, so every report sees the state a
one-by-one replay would. ``batch_size`` 1 infers each tick alone and reproduces the
live node's numbers bit for bit; larger batches change them at float32 rounding only
(matrix products group sums differently; test/integration/bags/test_replay_batched.py bounds it).
With ``workers`` >= 1 the network calls run in that many forked processes
(:mod:`ngc_ros.bags.replay_workers`) while this process decodes and pushes the next
messages; the groups are closed at the same messages, so every call gets the same
windows, and the outputs and reports are written in message order once the calls ahead
of them are answered: the output bag is the one-process bag, byte for byte. A report
due while calls are in flight is written later with what ``begin`` had counted when it
fell due (:func:`deferred_state`).
Input PoseArrays are read straight from their CDR bytes (the same values as
deserialising them, which the tests check on the bundled bags).
"""

from __future__ import annotations

import copy
import dataclasses
import sys
import time
from collections import Counter, deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from tqdm import tqdm

from msg_adapters.cdr import CdrFormatError
from msg_adapters.diagnostics import diagnostic_array
from msg_adapters.topics import qos_profile
from ngc_ros.bags.errors import (
    BagCorruptError,
    BagFormatError,
    BagNotFoundError,
    ConfigurationError,
    UnknownMessageTypeError,
)
from ngc_ros.bags.message_types import type_name_of
from ngc_ros.bags.prediction_error import PredictionErrors
from ngc_ros.bags.qos import DEFAULT_OFFERED_QOS, offered_qos_of
from ngc_ros.bags.reader import BagMessage, BagReader, SalvagingReader
from ngc_ros.bags.replay_summary import ReplaySummary, print_summary
from ngc_ros.bags.replay_workers import (
    InlineNetwork,
    Network,
    Result,
    network_closed,
    replay_network,
)
from ngc_ros.bags.writer import BagWriter
from ngc_ros.core.predictor_core import PredictorCore
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.devices import inference_device
from ngc_ros.pipeline.contract import DEFAULT_BATCH_SIZE, GROUND_TRUTH_TOPIC, NODE_NAME
from ngc_ros.pipeline.diagnostics import DiagnosticsReporter, PipelineState
from ngc_ros.pipeline.inputs import DecodedInput, InputDecoder, input_decoder
from ngc_ros.pipeline.outputs import PredictionOutputs
from ngc_ros.pipeline.parameters import (
    PredictorParameters,
    StartupError,
    parameters_from_values,
    read_params_file,
)
from ngc_ros.pipeline.throttled_log import ThrottledWarnings
from ngc_ros.pipeline.tick import PendingTick, PredictionPipeline, build_core

UNDECODABLE = 'undecodable_messages'  # throttle key: the diagnostics counter's name
T = TypeVar('T')


def snapshot(state: PipelineState) -> PipelineState:
    """A copy of ``state`` that later ticks do not change (for :func:`deferred_state`)."""
    return copy.deepcopy(state)


def deferred_state(at_report: PipelineState, now: PipelineState) -> PipelineState:
    """The state a report would have read had its ticks been ended when it was due.

    For a caller that begins ticks past a report before ending the ticks ahead of it
    (this replay with its network calls in flight): ``at_report`` is a
    :func:`snapshot` taken when the report was due, ``now`` the state once every tick
    begun before it, and none after it, has ended. What ``begin`` counts (frames pushed,
    rejected, reset, dropped; bodies and messages left out; the buffer fills, the
    interleaved bodies, and the warnings about them) is taken from ``at_report``; what
    ``end`` counts (inferences, label changes and ``unknown`` labels, the bounds' scored
    and missed joints, skipped frames, withheld non-finite outputs and their warnings:
    :meth:`ngc_ros.pipeline.tick.PredictionPipeline.end` keeps to that list) and the
    node's internal errors from ``now``.
    """
    stats = dataclasses.replace(at_report.stats, inferences=now.stats.inferences,
                                label_changes=now.stats.label_changes,
                                unknown_labels=now.stats.unknown_labels,
                                bound_scored=now.stats.bound_scored,
                                bound_missed=now.stats.bound_missed)
    begin_warnings = at_report.counters.warnings - at_report.counters.non_finite_outputs
    counters = dataclasses.replace(
        at_report.counters, skipped_frames=now.counters.skipped_frames,
        non_finite_outputs=now.counters.non_finite_outputs,
        internal_errors=now.counters.internal_errors,
        warnings=begin_warnings + now.counters.non_finite_outputs)
    return PipelineState(stats, counters, at_report.fills, at_report.interleaved,
                         at_report.horizon_ms, at_report.bound_target)


def load_parameters(params_file: str | Path | None = None,
                    model_path: str | None = None) -> PredictorParameters:
    """Parameters from `params_file` (default: the node's defaults), `model_path` on top.

    The file is read as the node reads it (`read_params_file`) and checked by the same
    schema; a deprecated name is warned about on stderr. A missing file is a
    `BagNotFoundError`, anything else wrong a `ConfigurationError`.
    """
    try:
        values = {} if params_file is None else read_params_file(params_file)
    except FileNotFoundError as err:
        raise BagNotFoundError(str(err)) from None
    except StartupError as err:
        raise ConfigurationError(str(err)) from None
    if model_path is not None:
        values['model_path'] = model_path
    try:
        return parameters_from_values(values, _print_warning)
    except StartupError as err:
        raise ConfigurationError(f'{params_file}: {err}' if params_file else str(err)) from None


def _print_warning(text: str) -> None:
    """Print one warning line to stderr, beside the progress bar."""
    tqdm.write(f'warning: {text}', file=sys.stderr)


def _core(params: PredictorParameters) -> PredictorCore:
    """The core the node builds from `params`; a misfit is a `ConfigurationError`."""
    try:
        return build_core(params)
    except StartupError as err:
        raise ConfigurationError(str(err)) from None


def _on_gpu(params: PredictorParameters) -> bool:
    """Whether ``params.device`` puts the network on a GPU; a missing one is a
    `ConfigurationError`, as at start-up."""
    try:
        return inference_device(params.device).type != 'cpu'
    except ValueError as err:  # DeviceUnavailable, or a name the schema let through
        raise ConfigurationError(str(err)) from None


@dataclass
class _DueReport:
    """A diagnostics report that fell due, with the state ``begin`` had left by then."""

    at_report: PipelineState


#: One queued message: (bag time, truth label | begun tick | None for a frame that
#: brought no new step | a report due at that time).
QueueItem = tuple[int, 'str | PendingTick | _DueReport | None']


class OfflineReplay:
    """Feeds bag messages through the predictor's pipeline and writes its outputs.

    ``network`` runs the ticks' windows (default: here, at once); a `WorkerNetwork`
    computes them in other processes while later messages are decoded and pushed, and
    the outputs are written in message order all the same.
    """

    def __init__(self, params: PredictorParameters, core: PredictorCore, decoder: InputDecoder,
                 writer: BagWriter, batch_size: int = DEFAULT_BATCH_SIZE,
                 network: Network | None = None) -> None:
        if batch_size < 1:
            raise ConfigurationError(f'batch_size must be >= 1 (got {batch_size})')
        self.params = params
        meta = core.runner.meta
        #: Bag time (s) of the message in hand: the clock warnings are throttled on.
        self._now_s = 0.0
        self._warn = ThrottledWarnings(_print_warning, lambda: self._now_s)
        # Bag time: no wall-clock latency.
        self.pipeline = PredictionPipeline(core, self._warn, clock=None)
        self.decoder = decoder
        self.outputs = PredictionOutputs.from_parameters(params, meta.edges)
        self.writer = writer
        self.batch_size = batch_size
        self.network = network or InlineNetwork(core.runner)
        self._offered = [offered_qos_of(qos_profile(params.output_qos, params.qos_depth))]
        self.errors = PredictionErrors(meta.horizon, params.max_gap_s)
        self.summary = ReplaySummary(
            horizon_s=meta.frame_period_s * np.arange(1, meta.horizon + 1),
            class_names=meta.class_names, layout=meta.layout, taxonomy=meta.taxonomy,
            label_set=params.label_set)
        self._reporter: DiagnosticsReporter | None = None
        self._next_report_ns = 0
        #: The open group: messages taken in since the last group was closed, in order.
        self._queue: list[QueueItem] = []
        self._queued_windows = 0
        #: Closed groups, oldest first, with their network answers (None: no windows).
        self._closed: deque[tuple[list[QueueItem], Result | None]] = deque()

    def feed(self, message: BagMessage) -> None:
        """One input message: diagnostics due by its time, then one pipeline tick on it.

        An undecodable input message goes through the pipeline as the node's does (it
        counts in ``undecodable_messages``); an undecodable ground-truth label is only
        counted in the summary. Both are warned about (see `_decoded`).
        """
        now = message.log_time_ns
        self._now_s = now / 1e9
        if message.topic == GROUND_TRUTH_TOPIC:
            label, problem = self._decoded(message, lambda m: m.decode().data)
            if problem is None:
                self._queue.append((now, label))
            return
        with self._timed('decode'):
            inputs, problem = self._decoded(message, self._input_of)
        if problem is not None:
            inputs = DecodedInput([], undecodable=problem)
        if self._reporter is None or self._next_report_ns <= now:
            self._close_group()
            self._report_until(now)
        self._now_s = now / 1e9  # ending ticks above moved it to the queued messages' times
        with self._timed('push and prepare'):
            pending = self.pipeline.begin([inputs])
        self._queue.append((now, pending))
        if pending is not None:
            self._queued_windows += len(pending.plan.windows)
            if self._queued_windows >= self.batch_size:
                self._close_group()

    def complete(self) -> None:
        """Run every queued tick's windows through the network and write all outputs."""
        self._close_group()
        self._drain(0)

    def _close_group(self) -> None:
        """Hand the open group's windows to the network; end groups the network is done with.

        Groups close at the same messages whatever the network, so each network call
        gets the same windows: a worker pool changes when outputs are written, not them.
        """
        if not self._queue:
            return
        windows = [item.plan.windows for _, item in self._queue if isinstance(item, PendingTick)]
        start = time.perf_counter()  # for the summary only: the output never sees it
        result = self.network.submit(windows, self.batch_size) if windows else None
        self.summary.network_s += time.perf_counter() - start
        self._closed.append((self._queue, result))
        self._queue, self._queued_windows = [], 0
        self._drain(self.network.in_flight)

    def _drain(self, in_flight: int) -> None:
        """End the closed groups in order while more than ``in_flight`` await the network
        or the oldest is answered; a due report is written when it is the oldest."""
        while self._closed:
            items, result = self._closed[0]
            waiting = sum(r is not None for _, r in self._closed)
            if result is not None and waiting <= in_flight and not result.ready():
                return
            self._closed.popleft()
            self._end_group(items, result)

    def _end_group(self, items: list[QueueItem], result: Result | None) -> None:
        """Write a closed group's outputs, truth labels and reports in message order."""
        start = time.perf_counter()
        outputs = iter(result.get() if result is not None else ())
        self.summary.network_s += time.perf_counter() - start
        for now, item in items:
            self._now_s = now / 1e9
            if isinstance(item, str):
                self.summary.note_truth(now, item)
            elif isinstance(item, _DueReport):
                self._write_report(now, item)
            else:
                self.summary.note_frame(now)
                if item is not None:
                    with self._timed('finish'):
                        predictions = self.pipeline.end(item, next(outputs))
                    self._write_predictions(now, predictions)

    @contextmanager
    def _timed(self, stage: str) -> Iterator[None]:
        """Add the block's wall time to the summary's ``stage_s[stage]`` (never to the bag)."""
        start = time.perf_counter()
        yield
        self.summary.stage_s[stage] += time.perf_counter() - start

    def _write_predictions(self, now: int, predictions: list) -> None:
        """Write one tick's output messages at bag time ``now`` and score them."""
        for prediction in predictions:
            with self._timed('encode'):
                messages = list(self.outputs.messages(prediction))
            with self._timed('write'):
                for topic, msg_type, payload in messages:
                    self._write(topic, type_name_of(msg_type), now, payload, self._offered)
            self.errors.add(prediction)
            self.summary.note_prediction(now, prediction.body_id, prediction.label)

    def _input_of(self, message: BagMessage) -> DecodedInput:
        """The decoded frames of an input message, read from its bytes."""
        return self.decoder.decode_cdr(message.data)

    def _decoded(self, message: BagMessage, decode: Callable[[BagMessage], T]
                 ) -> tuple[T | None, str | None]:
        """(``decode(message)``, None), or (None, why) counted and warned if the payload is bad.

        A type this installation does not know is no damage to skip: it still raises.
        """
        try:
            return decode(message), None
        except UnknownMessageTypeError:
            raise
        except (BagFormatError, CdrFormatError) as err:
            self.summary.undecodable += 1
            if isinstance(err, CdrFormatError):
                err = f'message on {message.topic} at {message.log_time_ns} ns is not a ' \
                      f'valid {message.type_name}: {err}'
            self._warn(UNDECODABLE, f'skipped a message: {err}')
            return None, str(err)

    def _write(self, topic: str, type_name: str, log_time_ns: int, payload: Any,
               offered: list[dict]) -> None:
        """Write one output message (object or CDR bytes), registering its topic on first use."""
        self.writer.add_topic(topic, type_name, offered)
        self.writer.write(topic, log_time_ns, payload)

    def _report_until(self, now_ns: int) -> None:
        """Queue every diagnostics report due (at `diagnostics_rate_hz`) up to `now_ns`.

        Each is written once the ticks before it have ended, with what ``begin`` had
        counted when it fell due (`deferred_state`): the bytes of a one-by-one replay.
        """
        period_ns = int(1e9 / self.params.diagnostics_rate_hz)
        if self._reporter is None:
            self._reporter = DiagnosticsReporter(
                f'/{NODE_NAME}: human motion prediction', self.params.input_topic, now_ns / 1e9)
            self._next_report_ns = now_ns + period_ns
        while self._next_report_ns <= now_ns:
            due = _DueReport(snapshot(self.pipeline.state()))
            self._closed.append(([(self._next_report_ns, due)], None))
            self._next_report_ns += period_ns
        self._drain(self.network.in_flight)

    def _write_report(self, due_ns: int, due: _DueReport) -> None:
        """Write one diagnostics report due at bag time ``due_ns``."""
        state = deferred_state(due.at_report, self.pipeline.state())
        status = self._reporter.report(due_ns / 1e9, self.summary.frames, state,
                                       self.pipeline.latency)
        array = diagnostic_array([status], due_ns)
        self._write(self.params.diagnostics_topic, type_name_of(array), due_ns, array,
                    [DEFAULT_OFFERED_QOS])

    def finish(self) -> ReplaySummary:
        """Complete the queued ticks; the summary, with the counters and errors filled in."""
        self.complete()
        stats, counters = self.pipeline.core.stats, self.pipeline.counters
        self.summary.accepted = stats.accepted
        self.summary.rejected = Counter(stats.rejected)
        self.summary.resets = Counter(stats.resets)
        self.summary.body_issues = Counter(counters.body_issues)
        self.summary.non_finite = counters.non_finite_outputs
        self.summary.error_m, self.summary.error_counts = self.errors.mean_error_m()
        return self.summary


def run_offline_replay(bag: str | Path, output: str | Path, params: PredictorParameters, *,
                       overwrite: bool = False, progress: bool = True,
                       batch_size: int = DEFAULT_BATCH_SIZE,
                       salvage: bool = False, workers: int = 0) -> ReplaySummary:
    """Replay `bag` into `output` with the node parameters `params`; print the summary.

    ``batch_size`` ticks share one network call (1: the live node's numbers bit for bit).
    ``workers`` >= 1 runs the network calls in that many forked processes beside the
    message work (0: in this process); the output bag is the same bytes either way.

    A damaged input bag is replayed up to the damage, the output finalised and the
    summary printed before its `BagCorruptError` is raised. With ``salvage`` every
    message the damaged files still hold is replayed instead (`SalvagingReader`), and
    what was recovered and lost is printed as a warning.
    """
    reader = SalvagingReader(bag) if salvage else BagReader(bag)
    replay_topics = [params.input_topic]
    if GROUND_TRUTH_TOPIC in reader.topics:
        replay_topics.append(GROUND_TRUTH_TOPIC)
    custom = {'ngc_ros.replay_of': Path(bag).name,
              'ngc_ros.model': Path(params.model_path).name or 'embedded default model'}
    damage: BagCorruptError | None = None
    if workers < 0:
        raise ConfigurationError(f'workers must be >= 0 (got {workers})')
    if workers and _on_gpu(params):
        raise ConfigurationError(
            f'workers={workers} with device {params.device}: the worker processes are '
            'forked after the model is loaded, which CUDA does not survive; replay on '
            'a GPU in one process (workers 0)')
    threads = params.inference_threads or 1
    with compute_threads(threads):
        core = _core(dataclasses.replace(params, inference_threads=threads))
        decoder = input_decoder(params.input_type, core.input_joints,
                                params.max_bodies_per_message)
        info = reader.require_topic(params.input_topic, type_name_of(decoder.msg_type))
        # Forked before the writer opens and the progress bar starts its thread.
        network = replay_network(core.runner, workers, threads)
        with network_closed(network), \
                BagWriter(output, overwrite=overwrite, custom_data=custom) as writer:
            replay = OfflineReplay(params, core, decoder, writer, batch_size, network)
            start = time.perf_counter()
            bar = tqdm(total=info.message_count, unit='frame', disable=not progress,
                       desc='replay', leave=False)
            try:
                for message in reader.messages(replay_topics):
                    replay.feed(message)
                    bar.update(message.topic == params.input_topic)
            except BagCorruptError as err:
                damage = err
            finally:
                bar.close()
            summary = replay.finish()
            summary.wall_s = time.perf_counter() - start
    print_summary(summary, output)
    if isinstance(reader, SalvagingReader):
        for report in reader.reports:
            if report.damaged_chunks or report.skipped_bytes or report.lost:
                print(f'warning: {report.describe()}', file=sys.stderr)
    if damage is not None:
        raise damage
    return summary
