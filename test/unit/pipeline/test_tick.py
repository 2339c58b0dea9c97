"""A tick of the pipeline as the node runs it, published to a fake publisher, no rclpy.

Each test drives :class:`~ngc_ros.pipeline.tick.PredictionPipeline` with decoded input
messages and hands its predictions' output messages to a ``RecordingPublisher``
(``publish_tick``, what the node's tick does), then checks which messages were
published, how many, on which topics and what they carry against the bare core's own
step on the same frames.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from node_helpers import HORIZON, TAU, make_checkpoint
from pipeline_helpers import (
    SENSOR_FRAME,
    RecordingPublisher,
    pipeline_on,
    pose_input,
    publish_tick,
    stamps,
)
from rclpy.serialization import serialize_message

from msg_adapters.body_tracking import MISSING_JOINTS, BodyIssue, body_marker_array
from ngc_ros.core.predictor_core import Frame
from ngc_ros.pipeline.inputs import DecodedInput, input_decoder
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.pipeline.throttled_log import ThrottledWarnings
from ngc_ros.pipeline.tick import PredictionPipeline, build_core

MOTION, BOUNDS = '/human/predicted_motion', '/human/predicted_motion/bounds'
ACTION, SCORES = '/human/action', '/human/action/scores'
MARKERS = '/human/predicted_motion/markers'
BODY_0 = [MOTION, BOUNDS, ACTION, SCORES, MARKERS]


@pytest.fixture(scope='module')
def bounded(tmp_path_factory):
    """The tiny ntu-25 model, calibrated for bounds as a real checkpoint is."""
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25', bounds=True)


@pytest.fixture(scope='module')
def uncalibrated(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'plain.pt', 'ntu-25')


def fill(pipeline, outputs, publisher):
    """Tick the first TAU - 1 frames of body 0, one a tick: nothing may be published yet."""
    for stamp in stamps(TAU - 1):
        assert publish_tick(pipeline, outputs, [pose_input(stamp)], publisher) == []
    assert publisher.sent == []


def bare_step(checkpoint, frames_of_bodies):
    """The bare core's predictions for the same frames: {body id: Prediction}."""
    core = build_core(PredictorParameters(model_path=str(checkpoint)))
    for decoded in frames_of_bodies:
        for body_id, frame in decoded.frames:
            assert core.push(body_id, frame).accepted
    bodies = sorted({body for decoded in frames_of_bodies for body, _ in decoded.frames})
    return dict(zip(bodies, core.step_many(bodies), strict=True))


def test_nothing_is_published_while_the_buffer_fills_then_the_five_outputs(bounded):
    pipeline, outputs = pipeline_on(bounded)
    publisher = RecordingPublisher()
    fill(pipeline, outputs, publisher)
    last = stamps(TAU)[-1]
    [prediction] = publish_tick(pipeline, outputs, [pose_input(last)], publisher)
    assert publisher.topics() == BODY_0
    expected = bare_step(bounded, [pose_input(s) for s in stamps(TAU)])[0]
    [motion] = publisher.motions(MOTION)
    assert (motion.stamp_ns, motion.frame_id, motion.future.shape) == (
        last, SENSOR_FRAME, (HORIZON, 25, 3))
    np.testing.assert_allclose(motion.future, expected.future, rtol=0, atol=1e-6)
    assert motion.joint_names == expected.joint_names
    [bounds] = publisher.bounds(BOUNDS)
    assert bounds.stamp_ns == last                       # paired with the trajectory
    np.testing.assert_array_equal(bounds.radii, expected.bounds.astype(np.float32))
    assert publisher.labels(ACTION) == [expected.label]
    [scores] = publisher.scores(SCORES)
    np.testing.assert_array_equal(scores, expected.scores.astype(np.float32))
    assert prediction.stamp_ns == last and pipeline.core.stats.inferences == 1


def test_frames_between_two_ticks_give_one_set_for_the_newest(bounded):
    """Latest frame wins: three frames in one tick, one inference, two skipped."""
    pipeline, outputs = pipeline_on(bounded)
    publisher = RecordingPublisher()
    fill(pipeline, outputs, publisher)
    burst = stamps(3, first=TAU)
    publish_tick(pipeline, outputs, [pose_input(s) for s in burst], publisher)
    assert publisher.topics() == BODY_0
    assert [m.stamp_ns for m in publisher.motions(MOTION)] == [burst[-1]]
    assert pipeline.counters.skipped_frames == 2
    assert (pipeline.core.stats.accepted, pipeline.core.stats.inferences) == (TAU + 2, 1)
    publish_tick(pipeline, outputs, [pose_input(stamps(1, first=TAU + 3)[0])], publisher)
    assert publisher.topics() == BODY_0 * 2


def test_each_body_publishes_on_its_own_topics_in_body_order(bounded):
    pipeline, outputs = pipeline_on(bounded, input_type='body_markers', publish_markers=False)
    decoder = input_decoder('body_markers', 25, 16)
    publisher = RecordingPublisher()
    rng = np.random.default_rng(0)
    rest = {3: rng.normal(size=(25, 3)), 0: rng.normal(size=(25, 3))}
    messages = [decoder.decode_cdr(serialize_message(body_marker_array(
        {body: joints + 0.01 * k for body, joints in rest.items()}, stamp, SENSOR_FRAME)))
        for k, stamp in enumerate(stamps(TAU))]
    for decoded in messages[:-1]:
        assert publish_tick(pipeline, outputs, [decoded], publisher) == []
    predictions = publish_tick(pipeline, outputs, [messages[-1]], publisher)
    assert [p.body_id for p in predictions] == [0, 3]
    assert publisher.topics() == [MOTION, BOUNDS, ACTION, SCORES] + [
        f'{topic}/body_3' for topic in (MOTION, BOUNDS, ACTION, SCORES)]
    expected = bare_step(bounded, messages)
    for body, suffix in ((0, ''), (3, '/body_3')):
        [motion] = publisher.motions(MOTION + suffix)
        np.testing.assert_allclose(motion.future, expected[body].future, rtol=0, atol=1e-6)
    assert not np.allclose(publisher.motions(MOTION)[0].future,
                           publisher.motions(MOTION + '/body_3')[0].future)


def test_rejected_and_left_out_input_publishes_nothing_and_is_counted(bounded):
    warnings = []
    pipeline, outputs = pipeline_on(bounded, warnings)
    publisher = RecordingPublisher()
    fill(pipeline, outputs, publisher)
    repeat = stamps(TAU)[-1]
    publish_tick(pipeline, outputs, [pose_input(repeat)], publisher)
    assert publisher.topics() == BODY_0
    publisher.sent.clear()
    bad = [DecodedInput([], (BodyIssue(4, MISSING_JOINTS, (5,)),)),
           pose_input(stamps(1, first=TAU + 1)[0], joint_count=24), pose_input(repeat)]
    assert publish_tick(pipeline, outputs, bad, publisher) == []
    assert publisher.sent == []
    assert warnings == [
        ('body_issue_missing_joints',
         'body-tracking input left out body 4: missing joints (joints [5])'),
        ('rejected_joint_count', 'rejected a frame of body 0: joint_count'),
        ('rejected_stamp_repeat', 'rejected a frame of body 0: stamp_repeat')]
    assert pipeline.counters.body_issues == {MISSING_JOINTS: 1}
    assert pipeline.core.stats.rejected == {'joint_count': 1, 'stamp_repeat': 1}
    assert pipeline.counters.warnings == 3


def test_a_non_finite_prediction_is_withheld_and_warned(bounded, monkeypatch):
    warnings = []
    pipeline, outputs = pipeline_on(bounded, warnings)
    publisher = RecordingPublisher()
    fill(pipeline, outputs, publisher)
    finish = pipeline.core.finish

    def broken(plan, out):
        return [dataclasses.replace(p, future=np.full_like(p.future, np.nan)) if p else p
                for p in finish(plan, out)]
    monkeypatch.setattr(pipeline.core, 'finish', broken)
    assert publish_tick(pipeline, outputs, [pose_input(stamps(TAU)[-1])], publisher) == []
    assert publisher.sent == []
    assert pipeline.counters.non_finite_outputs == 1
    assert warnings == [('non_finite_outputs', 'withheld a non-finite prediction of body 0')]
    monkeypatch.setattr(pipeline.core, 'finish', finish)
    publish_tick(pipeline, outputs, [pose_input(stamps(1, first=TAU + 1)[0])], publisher)
    assert publisher.topics() == BODY_0                   # the next one is published


def test_a_checkpoint_without_bounds_warns_once_and_publishes_no_bounds(uncalibrated):
    warnings = []
    pipeline, outputs = pipeline_on(uncalibrated, warnings)
    assert [reason for reason, _ in warnings] == ['bounds_uncalibrated']
    publisher = RecordingPublisher()
    fill(pipeline, outputs, publisher)
    for stamp in stamps(2, first=TAU):
        publish_tick(pipeline, outputs, [pose_input(stamp)], publisher)
    assert publisher.topics() == [MOTION, ACTION, SCORES, MARKERS] * 2
    assert len(warnings) == 1 and pipeline.counters.warnings == 1


def test_begin_infer_end_publishes_the_bytes_ticks_publish(bounded):
    """Offline replay's split (begin many, one network call, end in order) gives the live
    node's messages byte for byte at one window a call."""
    inputs = [pose_input(stamp) for stamp in stamps(TAU + 4)]
    ticked, ticked_outputs = pipeline_on(bounded)
    live = RecordingPublisher()
    for decoded in inputs:
        publish_tick(ticked, ticked_outputs, [decoded], live)
    split, split_outputs = pipeline_on(bounded)
    replay = RecordingPublisher()
    pendings = [p for p in (split.begin([decoded]) for decoded in inputs) if p is not None]
    for pending, out in zip(pendings, split.infer(pendings, batch_size=1), strict=True):
        for prediction in split.end(pending, out):
            for message in split_outputs.messages(prediction):
                replay.publish(message)
    assert len(live.sent) == 5 * 5
    assert [(m.topic, m.payload) for m in replay.sent] == [(m.topic, m.payload)
                                                            for m in live.sent]
    assert split.counters == ticked.counters and split.core.stats == ticked.core.stats


def test_throttled_warnings_log_one_line_per_reason_and_count_the_rest(bounded):
    """The node's and replay's warn hook on the pipeline: a flood of one reason hides no
    other, and the next line logged after the period says how many it held back."""
    lines, now = [], [0.0]
    pipeline = PredictionPipeline(build_core(PredictorParameters(model_path=str(bounded))),
                                  ThrottledWarnings(lines.append, lambda: now[0]), clock=None)
    nan = np.full((25, 3), np.nan)
    flood = [DecodedInput([(0, Frame(stamp, nan, SENSOR_FRAME))]) for stamp in stamps(5)]
    pipeline.tick([*flood, DecodedInput([], undecodable='not a PoseArray')])
    assert lines == ['rejected a frame of body 0: non_finite',
                     'left out an input message: not a PoseArray']
    now[0] = 2.5                                  # past the 2 s period
    pipeline.tick([DecodedInput([(0, Frame(stamps(1, first=9)[0], nan, SENSOR_FRAME))])])
    assert lines[-1] == 'rejected a frame of body 0: non_finite (4 similar suppressed)'
    assert len(lines) == 3 and pipeline.counters.warnings == 7
    assert pipeline.core.stats.rejected == {'non_finite': 6}
