"""Topics as ROS defines them: each contract topic's message class, names, QoS profiles.

For code that must name a message type, check a topic name or pick a QoS profile
without converting a message: the pipeline layer (``ngc_ros.pipeline``) chooses what to
subscribe to and which types its outputs have and validates the topic and QoS
parameters, and may reach ROS only through this package; the node subscribes and
publishes with these profiles and offline replay records what the node offers.
"""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseArray
from rclpy.exceptions import InvalidTopicNameException
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.validate_topic_name import validate_topic_name
from std_msgs.msg import Float32MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

__all__ = ['DiagnosticArray', 'DiagnosticStatus', 'Float32MultiArray', 'MarkerArray',
           'MultiDOFJointTrajectory', 'PoseArray', 'String', 'QOS_NAMES', 'is_topic_name',
           'qos_profile']

_RELIABILITY = {
    # Trackers publish best effort (sensor data); a reliable reader would not match them.
    'sensor_data': ReliabilityPolicy.BEST_EFFORT,
    'reliable': ReliabilityPolicy.RELIABLE,
}
#: The profile names the ``input_qos`` / ``output_qos`` parameters take.
QOS_NAMES = tuple(_RELIABILITY)


def is_topic_name(name: str) -> bool:
    """Whether ``name`` is a valid (absolute or relative) ROS topic name, by rcl's rule."""
    try:
        return validate_topic_name(name)
    except InvalidTopicNameException:
        return False


def qos_profile(name: str, depth: int) -> QoSProfile:
    """Return the keep-last, volatile profile ``name`` ('sensor_data' | 'reliable')."""
    if name not in _RELIABILITY:
        raise ValueError(f'QoS must be one of {QOS_NAMES}, got {name!r}')
    if depth < 1:
        raise ValueError(f'QoS depth must be >= 1, got {depth}')
    return QoSProfile(reliability=_RELIABILITY[name], durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=depth)
