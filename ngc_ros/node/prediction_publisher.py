"""Publishing of predictions, one set of topics per tracked body.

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


class _BodyPublishers:
    """The publishers of one body's outputs."""

    def __init__(self, node: Node, topics: OutputTopics, body_id: int, qos: QoSProfile) -> None:
        self.motion = node.create_publisher(
            MultiDOFJointTrajectory, body_topic(topics.predicted_motion, body_id), qos)
        self.action = node.create_publisher(String, body_topic(topics.action, body_id), qos)
        self.scores = node.create_publisher(
            Float32MultiArray, body_topic(topics.action_scores, body_id), qos)
        self.markers: Publisher | None = None
        if topics.markers is not None:
            self.markers = node.create_publisher(
                MarkerArray, body_topic(topics.markers, body_id), qos)


class PredictionPublisher:
    """Converts predictions to messages and publishes them on their body's topics."""

    def __init__(self, node: Node, topics: OutputTopics, qos: QoSProfile,
                 edges: Sequence[tuple[int, int]], marker_style: SkeletonMarkerStyle) -> None:
        self._node = node
        self._topics = topics
        self._qos = qos
        self._edges = edges
        self._marker_style = marker_style
        self._bodies = {0: _BodyPublishers(node, topics, 0, qos)}

    def publish(self, prediction: Prediction) -> None:
        """Publish trajectory, label, scores and (if enabled) markers of one prediction."""
        body_id = prediction.body_id
        if body_id not in self._bodies:
            self._bodies[body_id] = _BodyPublishers(self._node, self._topics, body_id, self._qos)
        publishers = self._bodies[body_id]
        publishers.motion.publish(trajectory_from_motion(
            prediction.future, prediction.stamp_ns, prediction.frame_id,
            prediction.joint_names, prediction.dt_s))
        publishers.action.publish(label_message(prediction.label))
        publishers.scores.publish(scores_message(prediction.scores))
        if publishers.markers is not None:
            publishers.markers.publish(skeleton_markers(
                prediction.future, prediction.observed[-1], self._edges, prediction.stamp_ns,
                prediction.frame_id, body_id, self._marker_style))
