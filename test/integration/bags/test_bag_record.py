"""`record` over real DDS: a recording stopped by a signal or its duration is a whole bag."""

from __future__ import annotations

import signal
import subprocess

import pytest
from bag_helpers import cli_command, cli_env, run_cli
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ngc_ros.bags.live import RosSession
from ngc_ros.bags.reader import BagReader

TOPIC = '/ngc_ros_test/chatter'
MESSAGES = 40


@pytest.fixture
def session():
    with RosSession('record_test_publisher') as ros:
        yield ros


def _publish_to_recorder(session, recorder, reliability=ReliabilityPolicy.RELIABLE):
    """Publish MESSAGES strings once the recorder has subscribed, and let them arrive."""
    publisher = session.node.create_publisher(
        String, TOPIC, QoSProfile(depth=MESSAGES, reliability=reliability))
    assert session.spin_until(lambda: publisher.get_subscription_count() > 0, 15), (
        'the recorder never subscribed')
    for i in range(MESSAGES):
        publisher.publish(String(data=f'message {i}'))
        session.spin_for(0.005)
    session.spin_for(0.5)
    assert recorder.poll() is None, 'the recorder exited early'


@pytest.mark.parametrize('stop', [signal.SIGINT, signal.SIGTERM])
def test_signal_leaves_a_complete_bag(tmp_path, session, stop):
    bag = tmp_path / 'recorded'
    recorder = subprocess.Popen(cli_command('record', bag, '--topics', TOPIC), env=cli_env(),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _publish_to_recorder(session, recorder)
    finally:
        recorder.send_signal(stop)
        out, err = recorder.communicate(timeout=20)
    assert recorder.returncode == 0, err
    assert 'Traceback' not in err
    assert f'{TOPIC}: {MESSAGES} messages' in out
    assert (bag / 'metadata.yaml').exists()
    reader = BagReader(bag)
    assert reader.topics[TOPIC].message_count == MESSAGES
    assert [m.decode().data for m in reader.messages()] == [
        f'message {i}' for i in range(MESSAGES)]


def test_duration_ends_recording_and_keeps_best_effort_qos(tmp_path, session):
    bag = tmp_path / 'timed'
    recorder = subprocess.Popen(
        cli_command('record', bag, '--topics', TOPIC, '--duration', '6'), env=cli_env(),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _publish_to_recorder(session, recorder, ReliabilityPolicy.BEST_EFFORT)
        out, err = recorder.communicate(timeout=20)
    finally:
        recorder.kill()
    assert recorder.returncode == 0, err
    info = BagReader(bag).topics[TOPIC]
    assert info.offered_qos[0]['reliability'] == 'best_effort'
    assert 0 < info.message_count <= MESSAGES  # best effort may lose some, never invent


def test_existing_output_is_a_clean_error(tmp_path):
    (tmp_path / 'taken').mkdir()
    result = run_cli('record', tmp_path / 'taken', '--topics', TOPIC, '--duration', '0')
    assert result.returncode == 3
    assert 'already exists' in result.stderr and 'Traceback' not in result.stderr
