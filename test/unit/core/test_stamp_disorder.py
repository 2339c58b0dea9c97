"""The stamp disorder policy: small disorder drops frames, only a real jump resets.

A 30 Hz body stream is delivered to the core in the orders real deployments produce
(pairs swapped in transit, a frame now and then late, every message twice, a second
publisher behind or with another frame id), one tick per delivered frame as the node
ticks with ``tick_mode: every_frame``; the outputs are counted against the same stream
delivered in order. The model is a small random one (``tiny_checkpoint``).
"""
from __future__ import annotations

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from ngc_ros.core.frame_buffer import FrameBuffer
from ngc_ros.core.interleaving import MIN_OUT_OF_PLACE
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import (
    DiagnosticsReporter,
    LatencyWindow,
    PipelineCounters,
    PipelineState,
)
from ngc_ros.pipeline.inputs import DecodedInput
from ngc_ros.pipeline.tick import PredictionPipeline

MS = 1_000_000
PERIOD_NS = 33_333_333          # a 30 Hz tracker
FRAMES = 146                    # ~4.9 s of it
START_NS = 1_000_000 * MS
MAX_GAP_S = 0.5                 # the parameter's default

#: One delivered frame: (stamp, frame id, source); source 1 is a second publisher.
Delivery = tuple[int, str, int]


def joints(stamp_ns: int, source: int = 0) -> np.ndarray:
    """A 5-joint body that keeps moving; a second source sees it 5 cm off."""
    t = stamp_ns * 1e-9
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.1, 1.0], [0.0, -0.1, 1.0],
                     [0.3 * np.sin(3 * t), 0.0, 1.5], [0.2 * np.cos(2 * t), 0.2, 0.5]]
                    ) + 0.05 * source


def in_order(count: int = FRAMES) -> list[Delivery]:
    return [(START_NS + k * PERIOD_NS, 'cam', 0) for k in range(count)]


def make_core(checkpoint) -> PredictorCore:
    return PredictorCore(ModelRunner.from_checkpoint(checkpoint),
                         CoreConfig(max_gap_s=MAX_GAP_S))


def outputs(core: PredictorCore, deliveries: list[Delivery]) -> int:
    """Predictions made, one tick after each delivered frame that the core accepted."""
    made = 0
    for stamp, frame_id, source in deliveries:
        if core.push(0, Frame(stamp, joints(stamp, source), frame_id)).accepted:
            made += core.step(0) is not None
    return made


@pytest.fixture
def baseline(tiny_checkpoint) -> int:
    made = outputs(make_core(tiny_checkpoint), in_order())
    assert made > FRAMES - 10   # all but the frames that fill the first window
    return made


def swapped_pairs() -> list[Delivery]:
    """Frames 1, 0, 3, 2, ...: each pair swapped in transit (±33 ms)."""
    frames = in_order()
    return [frames[k ^ 1] for k in range(len(frames))]


def one_in_ten_late() -> list[Delivery]:
    """Every tenth frame 50 ms late: delivered after its successor (33 ms later)."""
    frames = in_order()
    for k in range(5, len(frames) - 1, 10):
        frames[k], frames[k + 1] = frames[k + 1], frames[k]
    return frames


def every_message_twice() -> list[Delivery]:
    return [frame for frame in in_order() for _ in range(2)]


def second_publisher(behind_ns: int, frame_id: str = 'cam') -> list[Delivery]:
    """Beside each frame, the same body from a second publisher whose stamps are
    ``behind_ns`` older (a bag played beside the live tracker)."""
    return [delivery for stamp, _, _ in in_order()
            for delivery in ((stamp, 'cam', 0), (stamp - behind_ns, frame_id, 1))]


@pytest.mark.parametrize(('deliveries', 'share'), [
    (swapped_pairs, 0.45),         # the older frame of each pair is dropped
    (one_in_ten_late, 0.70),
    (every_message_twice, 0.70),
    (lambda: second_publisher(200 * MS), 0.70),
])
def test_small_disorder_keeps_most_outputs_and_resets_nothing(tiny_checkpoint, baseline,
                                                              deliveries, share):
    core = make_core(tiny_checkpoint)
    made = outputs(core, deliveries())
    assert made >= share * baseline, (made, baseline)
    assert not core.stats.resets
    dropped = core.stats.rejected['stamp_late'] + core.stats.rejected['stamp_repeat']
    assert dropped > 0 and core.stats.accepted + dropped == len(deliveries())


def test_late_and_repeated_frames_are_dropped_and_counted_apart(tiny_checkpoint):
    core = make_core(tiny_checkpoint)
    outputs(core, in_order(20))
    newest = in_order(20)[-1][0]
    before = core.step(0)
    late = core.push(0, Frame(newest - 300 * MS, joints(newest), 'cam'))
    repeat = core.push(0, Frame(newest, joints(newest), 'cam'))
    assert (late.accepted, late.reason, late.reset) == (False, 'stamp_late', False)
    assert (repeat.accepted, repeat.reason, repeat.reset) == (False, 'stamp_repeat', False)
    assert core.stats.rejected == {'stamp_late': 1, 'stamp_repeat': 1}
    assert core.step(0) is before   # the buffer is as it was


def test_a_real_jump_back_of_two_seconds_still_resets(tiny_checkpoint):
    core = make_core(tiny_checkpoint)
    outputs(core, in_order(20))
    back = in_order(20)[-1][0] - 2_000 * MS
    verdict = core.push(0, Frame(back, joints(back), 'cam'))
    assert (verdict.accepted, verdict.reset, verdict.reason) == (True, True, 'stamp_backwards')
    assert core.stats.resets == {'stamp_backwards': 1} and core.step(0) is None   # refilling
    again = [(back + k * PERIOD_NS, 'cam', 0) for k in range(1, 20)]
    assert outputs(core, again) > 0    # and it resumes from the new stamps


def test_the_tolerance_is_max_gap_s_either_way():
    buffer = FrameBuffer(0.2, MAX_GAP_S, 100)
    buffer.append(START_NS, np.zeros((5, 3)), 'cam')
    gap_ns = round(MAX_GAP_S * 1e9)
    assert buffer.drop_reason(START_NS - gap_ns) == 'stamp_late'
    assert buffer.drop_reason(START_NS - gap_ns - 1) is None
    assert buffer.reset_reason(START_NS - gap_ns - 1, 'cam') == 'stamp_backwards'
    assert buffer.reset_reason(START_NS + gap_ns, 'cam') is None
    assert buffer.reset_reason(START_NS + gap_ns + 1, 'cam') == 'gap'


@pytest.mark.parametrize('deliveries', [swapped_pairs, one_in_ten_late, every_message_twice])
def test_one_trackers_disorder_is_not_taken_for_two_publishers(tiny_checkpoint, deliveries):
    core = make_core(tiny_checkpoint)
    outputs(core, deliveries())
    assert core.stats.interleaved_sources == 0 and core.interleaved_bodies() == []


@pytest.mark.parametrize('deliveries', [
    lambda: second_publisher(200 * MS),                   # its frames dropped as late
    lambda: second_publisher(1_000 * MS),                 # beyond max_gap_s: resets
    lambda: second_publisher(-10 * MS, 'other_camera'),   # ahead, another frame id
])
def test_two_publishers_on_one_topic_are_spotted_once(tiny_checkpoint, deliveries):
    core = make_core(tiny_checkpoint)
    frames = deliveries()
    outputs(core, frames[:2 * MIN_OUT_OF_PLACE + 2])
    assert core.interleaved_bodies() == [0] and core.stats.interleaved_sources == 1
    outputs(core, frames[2 * MIN_OUT_OF_PLACE + 2:])
    assert core.stats.interleaved_sources == 1     # once while it lasts
    outputs(core, [(stamp + 10_000 * MS, 'x', 0) for stamp, _, _ in in_order(40)])
    assert core.interleaved_bodies() == []          # one source again


def test_diagnostics_and_warnings_report_the_new_counters(tiny_checkpoint):
    warnings: list[tuple[str, str]] = []
    pipeline = PredictionPipeline(make_core(tiny_checkpoint),
                                  lambda reason, text: warnings.append((reason, text)))
    for stamp, frame_id, source in second_publisher(200 * MS)[:40]:
        pipeline.tick([DecodedInput([(0, Frame(stamp, joints(stamp, source), frame_id))])])
    newest = START_NS + 19 * PERIOD_NS
    pipeline.tick([DecodedInput([(0, Frame(newest, joints(newest), 'cam'))])])
    reasons = {reason for reason, _ in warnings}
    assert reasons == {'rejected_stamp_late', 'rejected_stamp_repeat', 'interleaved_sources',
                       'bounds_uncalibrated'}     # the tiny checkpoint has no bounds
    status = DiagnosticsReporter('predictor', 'input', 0.0).report(
        1.0, 41, PipelineState.of(pipeline.core, PipelineCounters()), LatencyWindow())
    values = {kv.key: kv.value for kv in status.values}
    assert (values['rejected_stamp_late'], values['rejected_stamp_repeat']) == ('20', '1')
    assert values['interleaved_sources'] == '1' and values['resets'] == '0'
    assert 'resets_stamp_repeat' not in values
    assert status.level == DiagnosticStatus.WARN and 'two publishers' in status.message
