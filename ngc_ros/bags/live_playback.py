"""Play a bag onto DDS for a live node and, optionally, record what the node answers.

The sequence a user would otherwise run by hand with `ros2 bag play` and `ros2 bag
record`: wait until something subscribes to the played topics and every recorded topic
has a publisher (so that no early output is lost), play in real time or at a rate
factor with `/clock`, keep listening for a moment after the last message for the answers
still in flight, then finalise the recording. Recorded messages are logged at the bag
time playback had reached, so they line up with the input in the output bag.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection
from dataclasses import dataclass, field

from ngc_ros.bags.errors import BagCorruptError
from ngc_ros.bags.player import BagPlayer
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.recorder import BagRecorder
from ngc_ros.bags.ros_session import STOP_REQUESTS, RosSession
from ngc_ros.bags.writer import BagWriter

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
