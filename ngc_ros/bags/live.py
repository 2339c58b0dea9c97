"""Bags on DDS: record topics, play a bag in real time, both around a live node.

`RosSession`: one rclpy context with one node, spun in the calling thread, for the bag
tools. Recording and playback both wait in `spin_for` / `spin_until`, so subscription
callbacks run while the tools pace themselves. Ctrl-C and SIGTERM (rclpy's signal
handlers shut the context down) surface as one of `STOP_REQUESTS`, which the tools treat
as "finish now".

`BagRecorder`, like `ros2 bag record`: a topic is subscribed once a publisher for it shows
up on the ROS graph: its type comes from the graph, and the subscription adapts to the
publishers' offered QoS (best effort if any publisher is best effort), which is also what
the bag stores for it. Messages are taken as serialised CDR and written straight through
to the bag, without decoding.

`BagPlayer`, like `ros2 bag play --clock`: each message goes out when the wall clock
reaches its log time, scaled by `rate`, with the recorded CDR bytes and a QoS chosen from
what the recorded publishers offered. `/clock` (rosgraph_msgs/Clock) carries the bag time,
both right before every message and at `clock_hz` in between, so nodes with
`use_sim_time` run on bag time.

`play_live`: the sequence a user would otherwise run by hand with `ros2 bag play` and
`ros2 bag record`: wait until something subscribes to the played topics and every
recorded topic has a publisher (so that no early output is lost), play in real time or at
a rate factor with `/clock`, keep listening for a moment after the last message for the
answers still in flight, then finalise the recording. Recorded messages are logged at the
bag time playback had reached, so they line up with the input in the output bag.

`NodeProcess`: the predictor node as a separate process, as `ros2 run ngc_ros predictor`
would start it. Parameters are given the ROS way (`--ros-args --params-file FILE -p
name:=value`), its output goes to a log file, and stopping sends SIGINT, the node's normal
way to end.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Collection, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock

from msg_adapters.stamps import clock_from_ns
from ngc_ros.bags.errors import BagCorruptError
from ngc_ros.bags.message_types import message_class
from ngc_ros.bags.qos import offered_qos_of, playback_profile, recording_profile
from ngc_ros.bags.reader import BagMessage, BagReader
from ngc_ros.bags.writer import BagWriter

STOP_REQUESTS = (KeyboardInterrupt, ExternalShutdownException)


class RosSession:
    """rclpy's default context initialised with a node named `name`, and shut down on exit.

    The default context is the one for which rclpy installs its SIGINT/SIGTERM handlers.
    """

    def __init__(self, name: str) -> None:
        rclpy.init()
        self.node = Node(name)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)

    def __enter__(self) -> RosSession:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def spin_for(self, seconds: float) -> None:
        """Run callbacks for `seconds` of wall time (forever if infinite)."""
        deadline = time.monotonic() + seconds
        while (remaining := deadline - time.monotonic()) > 0:
            if not rclpy.ok():
                raise ExternalShutdownException()
            self._executor.spin_once(timeout_sec=min(remaining, 0.1))

    def spin_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Run callbacks until `condition()` holds or `timeout_s` passes; whether it held."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() >= deadline:
                return False
            self.spin_for(0.05)
        return True

    def close(self) -> None:
        """Destroy the node and shut the context down (idempotent)."""
        self._executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()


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


DISCOVERY_PERIOD_S = 0.2


@dataclass
class PlaybackSettings:
    """How to play: which topics (None = all), how fast, and how long to wait around it."""

    topics: Collection[str] | None = None
    rate: float = 1.0
    clock_hz: float = 100.0
    wait_s: float = 10.0
    linger_s: float = 1.0


@dataclass
class PlaybackResult:
    """What was played and recorded; `damage` is set when the bag ended in damage."""

    published: dict[str, int]
    recorded: dict[str, int] = field(default_factory=dict)
    never_published: list[str] = field(default_factory=list)
    not_ready: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    stopped: bool = False
    damage: BagCorruptError | None = None


def play_live(reader: BagReader, settings: PlaybackSettings,
              recording: BagWriter | None = None, record_topics: Collection[str] = (),
              partner_alive: Callable[[], bool] = lambda: True) -> PlaybackResult:
    """Play `reader` onto DDS; with `recording`, record `record_topics` into it meanwhile.

    `partner_alive` (e.g. "the node's process still runs") cuts the initial wait short;
    when it turns False before playback, nothing is played.
    """
    with RosSession('ngc_ros_player') as session:
        player = BagPlayer(session, reader, settings.topics, settings.rate, settings.clock_hz)
        recorder = None
        if recording is not None:
            recorder = BagRecorder(session.node, recording, record_topics,
                                   clock=player.bag_time_ns)
            session.node.create_timer(DISCOVERY_PERIOD_S, recorder.discover)
        result = PlaybackResult(published=player.published)

        def ready() -> bool:
            return player.has_subscribers() and not (recorder and recorder.pending)

        start = time.monotonic()
        try:
            session.spin_until(lambda: ready() or not partner_alive(), settings.wait_s)
            if not ready():
                result.not_ready = ([] if player.has_subscribers() else ['a subscriber']) + (
                    [f'a publisher on {t}' for t in recorder.pending] if recorder else [])
            if not partner_alive():
                return result
            start = time.monotonic()
            try:
                player.play()
            except BagCorruptError as damage:
                result.damage = damage
            session.spin_for(settings.linger_s)
        except STOP_REQUESTS:
            result.stopped = True
        result.wall_s = time.monotonic() - start
        if recorder is not None:
            result.recorded = dict(recorder.received)
            result.never_published = list(recorder.pending)
        return result


STOP_TIMEOUT_S = 15.0
# The `predictor` console script's entry point, runnable without the package installed.
_ENTRY_POINT = 'import sys; from ngc_ros.cli.predictor_entry import main; sys.exit(main())'


class NodeProcess:
    """A running predictor node; a context manager that stops it on exit.

    ``env`` adds to this process's environment (e.g. its own ``ROS_DOMAIN_ID``).
    """

    def __init__(self, params_file: Path | None, overrides: dict[str, str],
                 log_path: Path, env: dict[str, str] | None = None) -> None:
        command = [sys.executable, '-c', _ENTRY_POINT, '--ros-args']
        if params_file is not None:
            command += ['--params-file', str(params_file)]
        for name, value in overrides.items():
            command += ['-p', f'{name}:={value}']
        self.command = command
        self.log_path = log_path
        log_path.parent.mkdir(parents=True, exist_ok=True)
        self._log = log_path.open('w')
        self._process = subprocess.Popen(command, stdout=self._log, stderr=subprocess.STDOUT,
                                         env={**os.environ, **(env or {})})

    @property
    def pid(self) -> int:
        """The node's process id (for sampling its CPU time and memory)."""
        return self._process.pid

    def __enter__(self) -> NodeProcess:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()

    def alive(self) -> bool:
        """Whether the node is still running."""
        return self._process.poll() is None

    def stop(self) -> int:
        """Stop the node (SIGINT, then kill if it hangs); its exit status."""
        if self.alive():
            self._process.send_signal(signal.SIGINT)
            try:
                self._process.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
        self._log.close()
        return self._process.returncode

    def log_tail(self, lines: int = 15) -> str:
        """The last lines the node logged."""
        return '\n'.join(self.log_path.read_text().splitlines()[-lines:])
