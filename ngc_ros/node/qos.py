"""QoS profiles selected by name in the node parameters."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

_RELIABILITY = {
    # Trackers publish best effort (sensor data); a reliable reader would not match them.
    'sensor_data': ReliabilityPolicy.BEST_EFFORT,
    'reliable': ReliabilityPolicy.RELIABLE,
}
QOS_NAMES = tuple(_RELIABILITY)


def qos_profile(name: str, depth: int) -> QoSProfile:
    """Return the keep-last, volatile profile ``name`` ('sensor_data' | 'reliable')."""
    if name not in _RELIABILITY:
        raise ValueError(f'QoS must be one of {QOS_NAMES}, got {name!r}')
    if depth < 1:
        raise ValueError(f'QoS depth must be >= 1, got {depth}')
    return QoSProfile(reliability=_RELIABILITY[name], durability=DurabilityPolicy.VOLATILE,
                      history=HistoryPolicy.KEEP_LAST, depth=depth)
