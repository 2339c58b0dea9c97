"""Publishes the output messages of predictions, one set of publishers per body.

What is published on which topic is :mod:`ngc_ros.node.prediction_outputs`, shared
with offline replay. Body 0's publishers exist from start-up, another body's are
created when it first yields a prediction.
"""

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile

from ngc_ros.core.predictor_core import Prediction
from ngc_ros.node.prediction_outputs import PredictionOutputs


class PredictionPublisher:
    """Publishes predictions on their body's topics, creating publishers as bodies appear."""

    def __init__(self, node: Node, outputs: PredictionOutputs, qos: QoSProfile) -> None:
        self._node = node
        self._outputs = outputs
        self._qos = qos
        self._publishers: dict[str, Publisher] = {
            topic: node.create_publisher(msg_type, topic, qos)
            for topic, msg_type in outputs.topics.of_body(0)}

    def publish(self, prediction: Prediction) -> None:
        """Publish every output message of one prediction."""
        for topic, msg_type, payload in self._outputs.messages(prediction):
            if topic not in self._publishers:
                self._publishers[topic] = self._node.create_publisher(msg_type, topic, self._qos)
            self._publishers[topic].publish(payload)
