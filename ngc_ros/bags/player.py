"""Play a bag onto DDS in real time (or scaled by a rate factor), publishing `/clock`.

Each message goes out when the wall clock reaches its log time, scaled by `rate`, with the
recorded CDR bytes and a QoS chosen from what the recorded publishers offered. `/clock`
(rosgraph_msgs/Clock) carries the bag time, both right before every message and at
`clock_hz` in between, so nodes with `use_sim_time` run on bag time, as under
`ros2 bag play --clock`.
"""

from __future__ import annotations

import time
from collections.abc import Collection

from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock

from msg_adapters.stamps import clock_from_ns
from ngc_ros.bags.message_types import message_class
from ngc_ros.bags.qos import playback_profile
from ngc_ros.bags.reader import BagMessage, BagReader
from ngc_ros.bags.ros_session import RosSession

CLOCK_TOPIC = '/clock'


class BagPlayer:
    """Publishes the `topics` of `reader` (default: all) through `session`'s node."""

    def __init__(self, session: RosSession, reader: BagReader,
                 topics: Collection[str] | None = None, rate: float = 1.0,
                 clock_hz: float = 100.0) -> None:
        if rate <= 0:
            raise ValueError(f'playback rate must be positive, got {rate}')
        self._session = session
        self._reader = reader
        self._rate = rate
        self._clock_period_s = 1.0 / clock_hz if clock_hz > 0 else None
        node = session.node
        infos = [reader.topics[t] for t in sorted(reader.topics if topics is None else topics)]
        self._publishers = {
            info.name: node.create_publisher(message_class(info.type_name), info.name,
                                             playback_profile(info.offered_qos))
            for info in infos}
        self._clock = (node.create_publisher(Clock, CLOCK_TOPIC, QoSProfile(depth=1))
                       if self._clock_period_s else None)
        self.published: dict[str, int] = dict.fromkeys(self._publishers, 0)
        self._wall_start: float | None = None
        self._bag_start_ns = 0
        self._bag_now_ns = 0

    def has_subscribers(self) -> bool:
        """Whether anything subscribes to at least one played topic."""
        return any(p.get_subscription_count() > 0 for p in self._publishers.values())

    def bag_time_ns(self) -> int:
        """The bag time playback has reached (0 before it starts)."""
        if self._wall_start is None:
            return 0
        elapsed_ns = int((time.monotonic() - self._wall_start) * self._rate * 1e9)
        return max(self._bag_now_ns, self._bag_start_ns + elapsed_ns)

    def play(self) -> None:
        """Publish every message at its time; returns after the last one."""
        for message in self._reader.messages(self._publishers):
            if self._wall_start is None:
                self._wall_start = time.monotonic()
                self._bag_start_ns = self._bag_now_ns = message.log_time_ns
            self._wait_for(message.log_time_ns)
            self._publish(message)

    def _wall_time_of(self, bag_ns: int) -> float:
        return self._wall_start + (bag_ns - self._bag_start_ns) / 1e9 / self._rate

    def _wait_for(self, bag_ns: int) -> None:
        """Run callbacks, ticking `/clock`, until the wall clock reaches bag time `bag_ns`."""
        due = self._wall_time_of(bag_ns)
        while (now := time.monotonic()) < due:
            if self._clock_period_s is None:
                self._session.spin_for(due - now)
                continue
            self._session.spin_for(min(due - now, self._clock_period_s))
            self._publish_clock(min(self.bag_time_ns(), bag_ns))

    def _publish_clock(self, bag_ns: int) -> None:
        self._bag_now_ns = max(self._bag_now_ns, bag_ns)
        if self._clock is not None:
            self._clock.publish(clock_from_ns(self._bag_now_ns))

    def _publish(self, message: BagMessage) -> None:
        self._publish_clock(message.log_time_ns)
        self._publishers[message.topic].publish(message.data)
        self.published[message.topic] += 1
