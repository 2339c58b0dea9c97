"""Offline replay: the node's pipeline driven by a bag, on bag time, into a new bag.

Each input message is decoded by the node's own input decoder (msg_adapters), pushed
into the same `PredictorCore` the node builds from the same parameters, and every
prediction becomes the node's output messages (msg_adapters builders, the node's topic
names per body), logged at the input message's bag time. Diagnostics follow the node's
periodic report on bag time, without the wall-clock latency figures, so that the output
bag is a pure function of the input bag, the model and the parameters: torch runs
deterministically on a fixed number of threads.

One input message is one tick (as the node's `every_frame` mode when it keeps up), so a
bag replayed here and played to a live node that keeps up give the same predictions.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from msg_adapters.action import label_message, scores_message
from msg_adapters.diagnostics import diagnostic_array
from msg_adapters.markers import SkeletonMarkerStyle, skeleton_markers
from msg_adapters.trajectory import trajectory_from_motion
from ngc_ros.bags.errors import BagCorruptError, ConfigurationError
from ngc_ros.bags.message_types import type_name_of
from ngc_ros.bags.prediction_error import PredictionErrors
from ngc_ros.bags.qos import DEFAULT_OFFERED_QOS, offered_qos_of
from ngc_ros.bags.reader import BagMessage, BagReader
from ngc_ros.bags.replay_summary import ReplaySummary, print_summary
from ngc_ros.bags.topics import GROUND_TRUTH_TOPIC
from ngc_ros.bags.writer import BagWriter
from ngc_ros.core.predictor_core import Prediction, PredictorCore
from ngc_ros.node.core_setup import build_core
from ngc_ros.node.diagnostics_report import DiagnosticsReporter, NodeCounters
from ngc_ros.node.input_decoding import InputDecoder, input_decoder
from ngc_ros.node.latency import LatencyWindow
from ngc_ros.node.parameters import PredictorParameters, StartupError
from ngc_ros.node.prediction_publisher import body_topic
from ngc_ros.node.predictor_node import NODE_NAME
from ngc_ros.node.qos import qos_profile


@contextmanager
def deterministic_torch(threads: int) -> Iterator[None]:
    """Deterministic algorithms on `threads` CPU threads, restoring the previous settings."""
    previous = torch.are_deterministic_algorithms_enabled(), torch.get_num_threads()
    torch.use_deterministic_algorithms(True)
    torch.set_num_threads(threads)
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(previous[0])
        torch.set_num_threads(previous[1])


def _core(params: PredictorParameters) -> PredictorCore:
    """The core the node builds from `params`; a misfit is a `ConfigurationError`."""
    try:
        return build_core(params)
    except StartupError as err:
        raise ConfigurationError(str(err)) from None


@dataclass
class _Outputs:
    """The node's output topics for one parameter set, registered on a writer as used."""

    params: PredictorParameters
    writer: BagWriter
    edges: tuple[tuple[int, int], ...]
    style: SkeletonMarkerStyle = field(init=False)

    def __post_init__(self) -> None:
        self.style = SkeletonMarkerStyle(lifetime_s=self.params.marker_lifetime_s)
        self._offered = [offered_qos_of(qos_profile(self.params.output_qos,
                                                    self.params.qos_depth))]

    def messages(self, prediction: Prediction) -> list[tuple[str, Any]]:
        """(topic, message) of everything the node publishes for one prediction."""
        p, body = self.params, prediction.body_id
        out = [
            (body_topic(p.predicted_motion_topic, body), trajectory_from_motion(
                prediction.future, prediction.stamp_ns, prediction.frame_id,
                prediction.joint_names, prediction.dt_s)),
            (body_topic(p.action_topic, body), label_message(prediction.label)),
            (body_topic(p.action_scores_topic, body), scores_message(prediction.scores)),
        ]
        if p.publish_markers:
            out.append((body_topic(p.markers_topic, body), skeleton_markers(
                prediction.future, prediction.observed[-1], self.edges, prediction.stamp_ns,
                prediction.frame_id, body, self.style)))
        return out

    def write(self, topic: str, log_time_ns: int, message: Any,
              offered: list[dict] | None = None) -> None:
        """Write one output message, registering its topic on first use."""
        self.writer.add_topic(topic, type_name_of(message), offered or self._offered)
        self.writer.write(topic, log_time_ns, message)


class OfflineReplay:
    """Feeds bag messages through the node's pipeline and writes its outputs."""

    def __init__(self, params: PredictorParameters, core: PredictorCore, decoder: InputDecoder,
                 writer: BagWriter) -> None:
        self.params = params
        self.core = core
        meta = core.runner.meta
        self.decoder = decoder
        self.outputs = _Outputs(params, writer, meta.edges)
        self.counters = NodeCounters()
        self.errors = PredictionErrors(meta.horizon, params.max_gap_s)
        self.summary = ReplaySummary(
            horizon_s=meta.frame_period_s * np.arange(1, meta.horizon + 1),
            class_names=meta.class_names, layout=meta.layout)
        self._reporter: DiagnosticsReporter | None = None
        self._next_report_ns = 0
        self._latency = LatencyWindow()  # stays empty: latency is wall-clock, not bag time

    def feed(self, message: BagMessage) -> None:
        """One input message: diagnostics due by its time, then decode, push and step."""
        now = message.log_time_ns
        if message.topic == GROUND_TRUTH_TOPIC:
            self.summary.note_truth(now, message.decode().data)
            return
        self._report_until(now)
        self.summary.note_frame(now)
        decoded = self.decoder.decode(message.decode())
        for issue in decoded.issues:
            self.counters.body_issues[issue.reason] += 1
        updated = sorted({body for body, frame in decoded.frames
                          if self.core.push(body, frame).accepted})
        for prediction in self.core.step_many(updated) if updated else ():
            if prediction is None:
                continue
            if not (np.isfinite(prediction.future).all() and np.isfinite(prediction.scores).all()):
                self.counters.non_finite_outputs += 1
                continue
            for topic, output in self.outputs.messages(prediction):
                self.outputs.write(topic, now, output)
            self.errors.add(prediction)
            self.summary.note_prediction(now, prediction.body_id, prediction.label)

    def _report_until(self, now_ns: int) -> None:
        """Write every diagnostics report due (at `diagnostics_rate_hz`) up to `now_ns`."""
        period_ns = int(1e9 / self.params.diagnostics_rate_hz)
        if self._reporter is None:
            self._reporter = DiagnosticsReporter(
                f'/{NODE_NAME}: human motion prediction', self.params.input_topic, now_ns / 1e9)
            self._next_report_ns = now_ns + period_ns
        while self._next_report_ns <= now_ns:
            status = self._reporter.report(self._next_report_ns / 1e9, self.summary.frames,
                                           self.core, self._latency, self.counters)
            self.outputs.write(self.params.diagnostics_topic, self._next_report_ns,
                               diagnostic_array([status], self._next_report_ns),
                               [DEFAULT_OFFERED_QOS])
            self._next_report_ns += period_ns

    def finish(self) -> ReplaySummary:
        """The summary, with the core's counters and the prediction errors filled in."""
        stats = self.core.stats
        self.summary.accepted = stats.accepted
        self.summary.rejected = Counter(stats.rejected)
        self.summary.resets = Counter(stats.resets)
        self.summary.body_issues = Counter(self.counters.body_issues)
        self.summary.non_finite = self.counters.non_finite_outputs
        self.summary.error_m, self.summary.error_counts = self.errors.mean_error_m()
        return self.summary


def run_offline_replay(bag: str | Path, output: str | Path, params: PredictorParameters, *,
                       overwrite: bool = False, progress: bool = True) -> ReplaySummary:
    """Replay `bag` into `output` with the node parameters `params`; print the summary.

    A damaged input bag is replayed up to the damage, the output finalised and the
    summary printed before its `BagCorruptError` is raised.
    """
    reader = BagReader(bag)
    replay_topics = [params.input_topic]
    if GROUND_TRUTH_TOPIC in reader.topics:
        replay_topics.append(GROUND_TRUTH_TOPIC)
    custom = {'ngc_ros.replay_of': Path(bag).name,
              'ngc_ros.model': Path(params.model_path).name or 'embedded default model'}
    damage: BagCorruptError | None = None
    with deterministic_torch(params.torch_threads or 1):
        core = _core(params)
        decoder = input_decoder(params.input_type, core.input_joints)
        info = reader.require_topic(params.input_topic, type_name_of(decoder.msg_type))
        with BagWriter(output, overwrite=overwrite, custom_data=custom) as writer:
            replay = OfflineReplay(params, core, decoder, writer)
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
    if damage is not None:
        raise damage
    return summary
