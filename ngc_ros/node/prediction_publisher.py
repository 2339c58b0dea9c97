"""The output messages of a prediction and their topics, one set of topics per body.

Topic rule for several bodies: body 0 (and every PoseArray input, which is body
0) publishes on the configured topics; body k != 0 publishes on the same topics
suffixed ``/body_<k>``, e.g. ``/human/action/body_3``. Headers are unchanged:
``frame_id`` stays the input's sensor frame. Body 0's publishers exist from
start-up, another body's are created when it first yields a prediction. RViz
shows each body's markers with a display of its own, so a marker array's
DELETEALL only clears that body's skeletons.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile
from std_msgs.msg import Float32MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters.action import label_message, scores_message
from msg_adapters.markers import SkeletonMarkerStyle, skeleton_markers
from msg_adapters.trajectory import trajectory_from_motion
from ngc_ros.core.predictor_core import Prediction
from ngc_ros.node.parameters import PredictorParameters


def body_topic(base: str, body_id: int) -> str:
    """Return the topic of ``body_id``'s output called ``base`` for body 0."""
    return base if body_id == 0 else f'{base}/body_{body_id}'


@dataclass(frozen=True)
class OutputTopics:
    """Base topic names of body 0; ``markers`` is None when markers are off."""

    predicted_motion: str
    action: str
    action_scores: str
    markers: str | None

    @classmethod
    def from_parameters(cls, params: PredictorParameters) -> 'OutputTopics':
        """The output topics configured by the node parameters."""
        return cls(params.predicted_motion_topic, params.action_topic,
                   params.action_scores_topic,
                   params.markers_topic if params.publish_markers else None)

    def of_body(self, body_id: int) -> list[tuple[str, type]]:
        """(topic, message type) of every output of ``body_id``, in publication order."""
        outputs = [(self.predicted_motion, MultiDOFJointTrajectory), (self.action, String),
                   (self.action_scores, Float32MultiArray)]
        if self.markers is not None:
            outputs.append((self.markers, MarkerArray))
        return [(body_topic(base, body_id), msg_type) for base, msg_type in outputs]


def prediction_messages(prediction: Prediction, topics: OutputTopics,
                        edges: Sequence[tuple[int, int]],
                        marker_style: SkeletonMarkerStyle) -> list[tuple[str, Any]]:
    """(topic, message) of everything published for one prediction, in order.

    Trajectory, label, scores and (if enabled) markers; shared by the live node
    and offline replay so that both emit the same messages.
    """
    p = prediction
    messages = [
        trajectory_from_motion(p.future, p.stamp_ns, p.frame_id, p.joint_names, p.dt_s),
        label_message(p.label),
        scores_message(p.scores),
    ]
    if topics.markers is not None:
        messages.append(skeleton_markers(p.future, p.observed[-1], edges, p.stamp_ns,
                                         p.frame_id, p.body_id, marker_style))
    return [(topic, msg) for (topic, _), msg in
            zip(topics.of_body(p.body_id), messages, strict=True)]


class PredictionPublisher:
    """Publishes predictions on their body's topics, creating publishers as bodies appear."""

    def __init__(self, node: Node, topics: OutputTopics, qos: QoSProfile,
                 edges: Sequence[tuple[int, int]], marker_style: SkeletonMarkerStyle) -> None:
        self._node = node
        self._topics = topics
        self._qos = qos
        self._edges = edges
        self._marker_style = marker_style
        self._publishers: dict[str, Publisher] = {
            topic: node.create_publisher(msg_type, topic, qos)
            for topic, msg_type in topics.of_body(0)}

    def publish(self, prediction: Prediction) -> None:
        """Publish every output message of one prediction."""
        for topic, msg in prediction_messages(prediction, self._topics, self._edges,
                                              self._marker_style):
            if topic not in self._publishers:
                self._publishers[topic] = self._node.create_publisher(type(msg), topic, self._qos)
            self._publishers[topic].publish(msg)
