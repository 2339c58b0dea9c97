"""Replay with network answers in flight writes what a replay that waits for each writes.

The network here computes every group at once in this process (the real inference) but
reports each answer as not ready until replay asks for it, so up to ``in_flight`` groups
stay open while later messages are decoded and pushed: the most deferral a worker pool
can cause, every time. The output bag must still equal the inline replay's byte for
byte, diagnostics reports (which count what those later pushes do) included.
"""

from __future__ import annotations

import dataclasses
from collections import Counter

import numpy as np
import pytest
from bag_helpers import REPO

from ngc_ros.bags.offline_replay import OfflineReplay, deferred_state, load_parameters
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.replay_workers import InlineNetwork
from ngc_ros.bags.writer import BagWriter
from ngc_ros.core.predictor_core import CoreStats, infer_window_lists
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.pipeline.contract import DIAGNOSTICS_TOPIC
from ngc_ros.pipeline.diagnostics import PipelineCounters, PipelineState
from ngc_ros.pipeline.inputs import input_decoder
from ngc_ros.pipeline.tick import build_core

BATCH = 5


class _Withheld:
    """An answer computed already but reported as not ready."""

    def __init__(self, outputs):
        self.outputs, self.asked = outputs, 0

    def ready(self):
        self.asked += 1
        return False

    def get(self):
        return self.outputs


class WithholdingNetwork:
    """Real inference, answers withheld until replay must wait for them."""

    def __init__(self, runner, in_flight):
        self.runner, self.in_flight, self.results = runner, in_flight, []

    def submit(self, window_lists, batch_size):
        self.results.append(_Withheld(infer_window_lists(self.runner, window_lists,
                                                         batch_size)))
        return self.results[-1]

    def close(self):
        pass


def _replay(bag, output, network_of):
    params = load_parameters()
    with compute_threads(1):
        core = build_core(params)
        decoder = input_decoder(params.input_type, core.input_joints,
                                params.max_bodies_per_message)
        network = network_of(core.runner)
        with BagWriter(output) as writer:
            replay = OfflineReplay(params, core, decoder, writer, BATCH, network)
            for message in BagReader(bag).messages([params.input_topic]):
                replay.feed(message)
            summary = replay.finish()
    messages = [(m.topic, m.log_time_ns, bytes(m.data)) for m in BagReader(output).messages()]
    return messages, summary, network


@pytest.mark.parametrize('bag', ['bad_input', 'demo_walk'])
def test_answers_in_flight_change_no_byte(tmp_path, bag):
    inline, inline_summary, _ = _replay(REPO / 'bags' / bag, tmp_path / 'inline', InlineNetwork)
    deferred, summary, network = _replay(REPO / 'bags' / bag, tmp_path / 'deferred',
                                         lambda runner: WithholdingNetwork(runner, 4))
    assert sum(result.asked for result in network.results) > 0  # it did defer
    reports = [m for m in inline if m[0] == DIAGNOSTICS_TOPIC]
    assert len(reports) >= 5
    assert deferred == inline
    assert (summary.ticks, summary.rejected) == (inline_summary.ticks, inline_summary.rejected)
    np.testing.assert_array_equal(summary.error_m, inline_summary.error_m)


def test_deferred_state_takes_begin_counts_from_the_snapshot_and_end_counts_from_now():
    at_report = PipelineState(
        CoreStats(accepted=10, rejected=Counter(nan=2), inferences=3, overflow_frames=1,
                  label_changes=1, unknown_labels=2),
        PipelineCounters(skipped_frames=1, undecodable_messages=2, non_finite_outputs=1,
                         warnings=6), {0: 0.5}, (0,))
    now = PipelineState(
        CoreStats(accepted=20, rejected=Counter(nan=5), inferences=8, overflow_frames=4,
                  label_changes=3, unknown_labels=5),
        PipelineCounters(skipped_frames=4, undecodable_messages=3, non_finite_outputs=2,
                         internal_errors=1, warnings=12), {0: 1.0, 1: 0.2}, ())
    state = deferred_state(at_report, now)
    assert state.stats == dataclasses.replace(at_report.stats, inferences=8, label_changes=3,
                                              unknown_labels=5)
    # 6 warnings at the report, 1 of them about a non-finite output: 5 from begin, + 2.
    assert state.counters == dataclasses.replace(
        at_report.counters, skipped_frames=4, non_finite_outputs=2, internal_errors=1,
        warnings=7)
    assert state.fills == {0: 0.5} and state.interleaved == (0,)
