"""`replay --live` over real DDS: paced playback with /clock, recording what comes back."""

from __future__ import annotations

import re
import subprocess
import time

import pytest
from bag_helpers import (
    PERIOD_NS,
    SKELETON_TOPIC,
    START_NS,
    cli_command,
    cli_env,
    run_cli,
    skeleton_stream,
    write_stream,
)
from geometry_msgs.msg import PoseArray
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from msg_adapters.stamps import header_fields, ns_from_clock
from ngc_ros.bags.live import RosSession
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter

ECHO_TOPIC = '/ngc_ros_test/echo'
FRAMES = 60  # two seconds at 30 Hz
RATE = 4.0


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('live') / 'input'
    with BagWriter(path, chunk_bytes=16 * 1024) as writer:  # chunks to lose half of
        write_stream(writer, skeleton_stream(FRAMES))
    return path


class EchoNode:
    """Stands in for the predictor: answers every skeleton with its stamp, and logs /clock."""

    def __init__(self, session: RosSession) -> None:
        node = session.node
        self.received: list[int] = []
        self.clock_ns: list[int] = []
        self._echo = node.create_publisher(String, ECHO_TOPIC, 10)
        node.create_subscription(PoseArray, SKELETON_TOPIC, self._answer, 100)
        node.create_subscription(Clock, '/clock', lambda m: self.clock_ns.append(
            ns_from_clock(m)), QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))

    def _answer(self, msg: PoseArray) -> None:
        stamp_ns, _ = header_fields(msg.header)
        self.received.append(stamp_ns)
        self._echo.publish(String(data=str(stamp_ns)))


def test_plays_paced_with_clock_and_records_the_answers(bag, tmp_path):
    recorded = tmp_path / 'answers'
    with RosSession('live_replay_echo') as session:
        echo = EchoNode(session)
        player = subprocess.Popen(
            cli_command('replay', bag, '--live', '--rate', RATE, '--record', recorded,
                        '--record-topics', ECHO_TOPIC, '--wait', '20', '--linger', '1'),
            env=cli_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 60
        while player.poll() is None and time.monotonic() < deadline:
            session.spin_for(0.05)
        out, err = player.communicate(timeout=10)
    assert player.returncode == 0, err
    stamps = [START_NS + i * PERIOD_NS for i in range(FRAMES)]
    assert echo.received == stamps
    # /clock ran on bag time, never backwards, from the first to the last frame.
    assert echo.clock_ns == sorted(echo.clock_ns)
    assert echo.clock_ns[0] >= START_NS and echo.clock_ns[-1] >= stamps[-1]
    assert len(echo.clock_ns) > FRAMES  # ticks between messages as well
    # Paced: no faster than the rate allows (bag span / rate), with generous headroom.
    wall_s = float(re.search(r'published \d+ messages in ([\d.]+) s', out).group(1))
    assert (stamps[-1] - stamps[0]) / 1e9 / RATE * 0.9 <= wall_s < 10
    answers = list(BagReader(recorded).messages())
    assert [int(m.decode().data) for m in answers] == stamps
    assert all(stamps[0] <= m.log_time_ns <= stamps[-1] + 3 * 10**9 for m in answers)


def test_unknown_topic_lists_the_bag_topics(bag):
    result = run_cli('replay', bag, '--live', '--topics', '/not/there', '--wait', '0')
    assert result.returncode == 5
    assert "no topic '/not/there'" in result.stderr and SKELETON_TOPIC in result.stderr
    assert 'Traceback' not in result.stderr


def test_missing_bag_is_a_clean_error(tmp_path):
    result = run_cli('replay', tmp_path / 'absent', '--live')
    assert result.returncode == 3
    assert 'no such file' in result.stderr and 'Traceback' not in result.stderr


def test_truncated_bag_plays_what_it_has_then_fails(bag, tmp_path):
    mcap_file, = bag.glob('*.mcap')
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(mcap_file.read_bytes()[:mcap_file.stat().st_size // 2])
    result = run_cli('replay', cut, '--live', '--rate', '20', '--wait', '0', '--linger', '0')
    assert result.returncode == 4
    published = int(re.search(r'published (\d+) messages', result.stdout).group(1))
    assert 0 < published < len(skeleton_stream(FRAMES))
    assert 'truncated' in result.stderr and 'Traceback' not in result.stderr
