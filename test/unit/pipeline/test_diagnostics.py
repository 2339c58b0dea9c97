"""The periodic DiagnosticStatus from the pipeline's counters, on a clock the test sets.

The reports go to the fake publisher as the node's diagnostics timer sends them; each
is read back (level, message, values) and checked against what the ticks did.
"""
from __future__ import annotations

import numpy as np
import pytest
from node_helpers import TAU, make_checkpoint
from pipeline_helpers import RecordingPublisher, pipeline_on, pose_input, publish_tick, stamps

from msg_adapters.diagnostics import ERROR, OK, WARN, status_fields
from msg_adapters.topics import DiagnosticStatus
from ngc_ros.pipeline.diagnostics import DiagnosticsReporter, InboxStats, percentiles
from ngc_ros.pipeline.outputs import OutputMessage


@pytest.fixture(scope='module')
def bounded(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25', bounds=True)


def report(publisher, reporter, now_s, messages, pipeline, inbox=InboxStats()):
    """Publish one report and return its (level, message, values)."""
    status = reporter.report(now_s, messages, pipeline.state(), pipeline.latency, inbox)
    publisher.publish(OutputMessage('/diagnostics', DiagnosticStatus, status))
    fields = status_fields(status)
    return fields.level, fields.message, fields.values


def test_reports_follow_the_ticks_counters_rates_and_levels(bounded):
    pipeline, outputs = pipeline_on(bounded)
    publisher, reporter = RecordingPublisher(), DiagnosticsReporter('predictor', 'in', 0.0)
    level, message, values = report(publisher, reporter, 1.0, 0, pipeline)
    assert (level, message) == (OK, 'waiting for input')
    assert (values['inference_latency_p50_ms'], values['bound_coverage_target']) == (
        'n/a', '0.9')
    frames = stamps(TAU + 2)
    for stamp in frames:
        publish_tick(pipeline, outputs, [pose_input(stamp)], publisher)
    publish_tick(pipeline, outputs, [pose_input(frames[-1])], publisher)     # a repeat
    level, message, values = report(publisher, reporter, 3.0, len(frames) + 1, pipeline)
    assert (level, message) == (WARN, '1 input problems since the last report')
    assert values['input_rate_hz'] == f'{(len(frames) + 1) / 2.0:.2f}'
    assert (values['messages_received'], values['frames_accepted'], values['inferences'],
            values['rejected_stamp_repeat'], values['warnings']) == ('8', '7', '3', '1', '1')
    assert values['buffer_fill_body_0'] == '1.00'
    level, message, _ = report(publisher, reporter, 4.0, len(frames) + 1, pipeline)
    assert (level, message) == (OK, 'ok')                     # no new trouble since
    pipeline.counters.internal_errors += 1
    level, message, values = report(publisher, reporter, 5.0, len(frames) + 1, pipeline,
                                    InboxStats(dropped_messages=2))
    assert level == ERROR and message.startswith('1 ticks failed since the last report')
    assert (values['internal_errors'], values['inbox_dropped_messages']) == ('1', '2')
    assert publisher.topics().count('/diagnostics') == 4


def test_percentiles_in_milliseconds_and_none_of_nothing():
    summary = percentiles(np.array([0.001, 0.002, 0.003, 0.010]))
    assert (summary.p50_ms, summary.max_ms, summary.count) == (
        pytest.approx(2.5), pytest.approx(10.0), 4)
    assert summary.cells() == ['2.50', f'{summary.p99_ms:.2f}', '10.00']
    with pytest.raises(ValueError, match='no samples'):
        percentiles([])
