"""Publishes the output messages of predictions, one set of publishers per body.

What is published on which topic is :mod:`ngc_ros.pipeline.outputs`, shared
with offline replay. The permanent bodies' publishers (body 0's, except under
``topic_preset: rep155``) exist from start-up and stay; another body's are created when
it first yields a prediction and destroyed by :meth:`retain` once the core has forgotten
that body (created afresh should it come back). Under REP-155 :meth:`retain` also
publishes the ids of the bodies whose publishers exist on ``/humans/bodies/tracked``.
A runtime change of the outputs (``publish_markers``, ``marker_lifetime_s``) takes effect
at the next prediction: a topic that was off gets its publisher then.

The tick worker creates and destroys them while the executor thread waits on the
node's waitables. A publisher's default QoS-event handlers are such waitables, and one
destroyed between the executor collecting and using it raises in the executor; so the
per-body publishers have no event handlers (no "incompatible QoS" log line for them;
the permanent ones keep theirs).
"""

from collections.abc import Collection

from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile

from msg_adapters.topics import String
from ngc_ros.core.predictor_core import Prediction
from ngc_ros.pipeline.outputs import PredictionOutputs


class PredictionPublisher:
    """Publishes predictions on their body's topics, creating publishers as bodies appear."""

    def __init__(self, node: Node, outputs: PredictionOutputs, qos: QoSProfile) -> None:
        self._node = node
        self._outputs = outputs
        self._qos = qos
        self._permanent = outputs.topics.permanent_bodies
        self._bodies: dict[int, dict[str, Publisher]] = {
            body_id: self._create(outputs.topics.of_body(body_id))
            for body_id in self._permanent}
        tracked = outputs.topics.tracked
        self._tracked = None if tracked is None else self._create([(tracked, String)])[tracked]

    def _create(self, topics: list[tuple[str, type]]) -> dict[str, Publisher]:
        """One publisher per (topic, message type), with rclpy's default event handlers."""
        return {topic: self._node.create_publisher(msg_type, topic, self._qos)
                for topic, msg_type in topics}

    def reconfigure(self, outputs: PredictionOutputs) -> None:
        """Publish the next predictions as ``outputs`` says (same topics, other options)."""
        self._outputs = outputs

    def publish(self, prediction: Prediction) -> None:
        """Publish every output message of one prediction."""
        body_id = prediction.body_id
        publishers = self._bodies.setdefault(body_id, {})
        for topic, msg_type, payload in self._outputs.messages(prediction):
            if topic not in publishers:
                publishers[topic] = self._node.create_publisher(
                    msg_type, topic, self._qos,
                    event_callbacks=PublisherEventCallbacks(use_default_callbacks=False))
            publishers[topic].publish(payload)

    def retain(self, live_bodies: Collection[int]) -> None:
        """Destroy the publishers of every body but the permanent ones that is not in
        ``live_bodies``; then publish the ids of the bodies left (REP-155 only)."""
        for body_id in [b for b in self._bodies
                        if b not in self._permanent and b not in live_bodies]:
            for publisher in self._bodies.pop(body_id).values():
                self._node.destroy_publisher(publisher)
        tracked = self._outputs.tracked_message(self._bodies)
        if tracked is not None:
            self._tracked.publish(tracked.payload)

    def destroy(self) -> None:
        """Destroy every publisher (the permanent ones too): the node stops publishing."""
        publishers = [p for body in self._bodies.values() for p in body.values()]
        for publisher in [*publishers, *([self._tracked] if self._tracked else [])]:
            self._node.destroy_publisher(publisher)
        self._bodies.clear()
        self._tracked = None
