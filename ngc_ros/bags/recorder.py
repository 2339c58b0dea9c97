"""Record DDS topics into a bag as their messages arrive, like `ros2 bag record`.

A topic is subscribed once a publisher for it shows up on the ROS graph: its type comes
from the graph, and the subscription adapts to the publishers' offered QoS (best effort
if any publisher is best effort), which is also what the bag stores for it. Messages are
taken as serialised CDR and written straight through to the bag, without decoding.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

from rclpy.node import Node

from ngc_ros.bags.message_types import message_class
from ngc_ros.bags.qos import offered_qos_of, recording_profile
from ngc_ros.bags.writer import BagWriter


class BagRecorder:
    """Subscribe `topics` on `node` as they appear and write their messages to `writer`.

    `clock` gives each message's log time in nanoseconds (default: wall clock, as
    `ros2 bag record`); call `discover()` periodically, e.g. from a timer.
    """

    def __init__(self, node: Node, writer: BagWriter, topics: Iterable[str],
                 clock: Callable[[], int] = time.time_ns) -> None:
        self._node = node
        self._writer = writer
        self._clock = clock
        self.pending = sorted({node.resolve_topic_name(t) for t in topics})
        self.received: dict[str, int] = {}
        self._subscriptions = []

    @property
    def subscribed(self) -> list[str]:
        """Topics that have a publisher and are being recorded."""
        return sorted(self.received)

    def discover(self) -> None:
        """Subscribe every pending topic that now has a publisher."""
        for topic in list(self.pending):
            publishers = self._node.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            type_name = publishers[0].topic_type
            offered = [offered_qos_of(p.qos_profile) for p in publishers]
            self._writer.add_topic(topic, type_name, offered)
            self._subscriptions.append(self._node.create_subscription(
                message_class(type_name), topic, self._writer_for(topic),
                recording_profile(offered), raw=True))
            self.received[topic] = 0
            self.pending.remove(topic)
            self._node.get_logger().info(f'recording {topic} [{type_name}]')

    def _writer_for(self, topic: str) -> Callable[[bytes], None]:
        def write(data: bytes) -> None:
            self._writer.write(topic, self._clock(), data)
            self.received[topic] += 1

        return write
