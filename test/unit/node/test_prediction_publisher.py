"""The node's per-body publishers on a fake node: created as bodies appear, destroyed when
the core forgets them, what each one sent (no rclpy context; the same on a real node and
its ROS graph: test/integration/node/test_node_parts.py)."""
from __future__ import annotations

import pytest
from node_helpers import TAU, make_checkpoint
from pipeline_helpers import pose_input, stamps
from rclpy.serialization import deserialize_message

from msg_adapters.body_ids import body_ids_from_message
from msg_adapters.topics import qos_profile
from ngc_ros.node.prediction_publisher import PredictionPublisher
from ngc_ros.pipeline.outputs import PredictionOutputs
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.pipeline.tick import build_core

MOTION, BOUNDS = '/human/predicted_motion', '/human/predicted_motion/bounds'
ACTION, SCORES = '/human/action', '/human/action/scores'
MARKERS = '/human/predicted_motion/markers'


class FakePublisher:
    """Records every payload published on its topic."""

    def __init__(self, msg_type: type, topic: str, event_callbacks: object) -> None:
        self.msg_type, self.topic, self.sent = msg_type, topic, []
        self.default_event_handlers = getattr(event_callbacks, 'use_default_callbacks', True)

    def publish(self, payload: object) -> None:
        self.sent.append(payload)


class FakeNode:
    """The two calls of an rclpy Node the publisher makes, recorded."""

    def __init__(self) -> None:
        self.publishers: dict[str, FakePublisher] = {}
        self.destroyed: list[str] = []

    def create_publisher(self, msg_type, topic, qos, event_callbacks=None) -> FakePublisher:
        assert topic not in self.publishers, f'a second publisher on {topic}'
        self.publishers[topic] = FakePublisher(msg_type, topic, event_callbacks)
        return self.publishers[topic]

    def destroy_publisher(self, publisher: FakePublisher) -> None:
        self.destroyed.append(publisher.topic)
        del self.publishers[publisher.topic]


@pytest.fixture(scope='module')
def checkpoint(tmp_path_factory):
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25', bounds=True)


def predictions_of(core, bodies, first=1):
    """One prediction per body after TAU frames of each (from period ``first`` on)."""
    for stamp in stamps(TAU, first):
        for body in bodies:
            [(_, frame)] = pose_input(stamp, body_id=body).frames
            assert core.push(body, frame).accepted
    return core.step_many(sorted(bodies))


def test_body_0_publishes_from_start_up_another_body_from_its_first_prediction(checkpoint):
    params = PredictorParameters(model_path=str(checkpoint))
    core, node = build_core(params), FakeNode()
    publisher = PredictionPublisher(
        node, PredictionOutputs.from_parameters(params, core.runner.meta.edges),
        qos_profile(params.output_qos, params.qos_depth))
    body_0 = [MOTION, BOUNDS, ACTION, SCORES, MARKERS]
    assert list(node.publishers) == body_0
    assert all(p.default_event_handlers for p in node.publishers.values())
    for prediction in predictions_of(core, (0, 3)):
        publisher.publish(prediction)
    body_3 = [f'{topic}/body_3' for topic in body_0]
    assert list(node.publishers) == body_0 + body_3
    assert [len(node.publishers[t].sent) for t in body_0 + body_3] == [1] * 10
    assert not any(node.publishers[t].default_event_handlers for t in body_3)
    assert all(isinstance(node.publishers[t].sent[0], bytes) for t in body_0 + body_3)
    publisher.retain(core.bodies())
    assert node.destroyed == []
    later = stamps(1, TAU + 1)[0] + int(core.config.forget_after_s * 1e9)
    [(_, frame)] = pose_input(later).frames
    core.push(0, frame)                                  # body 3 is forgotten now
    publisher.retain(core.bodies())
    assert node.destroyed == body_3 and list(node.publishers) == body_0
    publisher.retain([])                                 # body 0's stay
    assert list(node.publishers) == body_0
    publisher.destroy()
    assert node.publishers == {} and node.destroyed == body_3 + body_0


def test_under_rep155_each_body_is_listed_on_tracked_while_its_publishers_exist(checkpoint):
    params = PredictorParameters(model_path=str(checkpoint), topic_preset='rep155',
                                 publish_markers=False)
    core, node = build_core(params), FakeNode()
    publisher = PredictionPublisher(
        node, PredictionOutputs.from_parameters(params, core.runner.meta.edges),
        qos_profile(params.output_qos, params.qos_depth))
    tracked = node.publishers['/humans/bodies/tracked']
    assert list(node.publishers) == ['/humans/bodies/tracked']     # no body before its first
    for prediction in predictions_of(core, (0, 3)):
        publisher.publish(prediction)
    publisher.retain(core.bodies())
    assert sorted(node.publishers) == sorted(
        ['/humans/bodies/tracked'] + [f'/humans/bodies/b{body}/{name}' for body in (0, 3)
                                      for name in ('predicted_motion', 'predicted_motion/bounds',
                                                   'action', 'action/scores')])
    publisher.retain([3])
    assert node.destroyed == [f'/humans/bodies/b0/{name}' for name in (
        'predicted_motion', 'predicted_motion/bounds', 'action', 'action/scores')]
    assert [body_ids_from_message(deserialize_message(payload, tracked.msg_type))
            for payload in tracked.sent] == [['b0', 'b3'], ['b3']]
