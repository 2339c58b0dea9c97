"""Bad input, round three (issue 28), against the predictor as its own process on real DDS:
parameters set while it runs, a paused /clock, a huge message, and signals at any moment.

The node is the installed ``predictor`` on the tiny checkpoint of ``node_helpers``; each test
moves its topics under a prefix of its own. Timings are compared within one run (a phase
with the trouble against one without), never against fixed figures of this machine.
"""
from __future__ import annotations

import re
import signal
import time
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseArray
from node_helpers import (
    DIAGNOSTICS_RATE_HZ,
    MANAGED_PREDICTOR,
    PERIOD_NS,
    PREDICTOR,
    SENSOR_FRAME,
    TAU,
    NodeProcess,
    PosePlayer,
    Probe,
    make_checkpoint,
    pose_parameters,
    skeleton,
)
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, SetParameters
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy as Reliability
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters.body_tracking import bodies_from_marker_array_cdr, body_marker_array
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.stamps import NS_PER_S, clock_from_ns, header_fields

#: How long a node's start-up may take here: its imports alone take seconds on a busy
#: 2-core machine (nothing is timed by it).
START_UP_S = 60.0


@pytest.fixture(scope='module')
def ntu_model(tmp_path_factory) -> Path:
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25')


@pytest.fixture(scope='module')
def k4abt_model(tmp_path_factory) -> Path:
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'k4abt.pt', 'k4abt-32')


def call(probe: Probe, client, request, what: str):
    """The response of one service call, spinning the probe meanwhile."""
    probe.spin_until(lambda: client.service_is_ready(), f'the {what} service')
    future = client.call_async(request)
    probe.spin_until(future.done, f'the {what} response')
    return future.result()


def set_parameter(probe: Probe, client, name: str, value: object):
    """``ros2 param set`` over DDS: the SetParametersResult of one parameter."""
    kinds = {bool: ('bool_value', ParameterType.PARAMETER_BOOL),
             float: ('double_value', ParameterType.PARAMETER_DOUBLE),
             int: ('integer_value', ParameterType.PARAMETER_INTEGER)}
    field, kind = kinds[type(value)]
    request = SetParameters.Request(parameters=[ParameterMsg(
        name=name, value=ParameterValue(type=kind, **{field: value}))])
    return call(probe, client, request, 'set_parameters').results[0]


def test_settable_parameters_change_a_running_node_and_the_rest_say_why_not(
        ros_context, ntu_model, tmp_path):
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix='/params_test')
    node = NodeProcess(tmp_path, pose_parameters(ntu_model, **probe.topic_parameters))
    setter = probe.node.create_client(SetParameters, '/predictor/set_parameters')
    describer = probe.node.create_client(DescribeParameters, '/predictor/describe_parameters')
    try:
        probe.connect(node, ('motion', 'markers', 'action', 'diagnostics'), START_UP_S)
        described = call(probe, describer, DescribeParameters.Request(
            names=['qos_depth', 'max_gap_s', 'publish_markers', 'label_dwell_s']),
            'describe_parameters').descriptors
        assert [d.read_only for d in described] == [True, True, False, False]
        assert 'QoS are made at start-up' in described[0].additional_constraints
        assert 'restart the node' in described[1].description
        assert described[2].additional_constraints.startswith('settable at runtime')

        refused = set_parameter(probe, setter, 'max_gap_s', 0.3)
        assert not refused.successful and 'read-only' in refused.reason
        out_of_range = set_parameter(probe, setter, 'diagnostics_rate_hz', 1e-12)
        assert (out_of_range.successful, out_of_range.reason) == (
            False, 'diagnostics_rate_hz must be in [0.001, 1000] Hz (got 1e-12)')

        player = PosePlayer(probe, 25)
        player.play_until_output(TAU)
        probe.spin_until(lambda: probe.messages['markers'], 'markers before switching them off')
        assert set_parameter(probe, setter, 'publish_markers', False).successful
        for name, value in (('label_dwell_s', 0.0), ('label_unknown_below', 0.999)):
            assert set_parameter(probe, setter, name, value).successful, name
        probe.spin_for(0.3)
        markers = len(probe.messages['markers'])
        labels = len(probe.messages['action'])
        for _ in range(3):
            player.play_until_output(1)
        probe.spin_for(0.3)
        assert len(probe.messages['markers']) == markers     # no marker since the set
        new_labels = [m.data for m in probe.messages['action'][labels:]]
        assert len(new_labels) >= 3 and set(new_labels) == {'unknown'}, new_labels

        def reports_in(seconds: float) -> int:
            before = len(probe.messages['diagnostics'])
            probe.spin_for(seconds)
            return len(probe.messages['diagnostics']) - before

        assert set_parameter(probe, setter, 'diagnostics_rate_hz', 50.0).successful
        probe.spin_for(0.2)
        # 50 Hz against the DIAGNOSTICS_RATE_HZ (5 Hz) it started with: 100 against 10
        assert reports_in(2.0) > 4 * 2.0 * DIAGNOSTICS_RATE_HZ
    finally:
        probe.close()
        assert node.stop() == 0, node.log()


def rss_mb(pid: int) -> float:
    """The resident memory of process ``pid`` (MB)."""
    status = Path(f'/proc/{pid}/status').read_text()
    return int(re.search(r'VmRSS:\s+(\d+) kB', status).group(1)) / 1024


def quiet_diagnostics(probe: Probe, timeout_s: float = 30.0) -> dict[str, str]:
    """The newest report once ``messages_received`` has stayed the same for a second."""
    deadline = time.monotonic() + timeout_s
    previous = None
    while True:
        probe.spin_for(1.0)
        assert probe.statuses(), 'no diagnostics'
        latest = probe.statuses()[-1]
        if previous is not None and latest['messages_received'] == previous:
            return latest
        assert time.monotonic() < deadline, 'the input never settled'
        previous = latest['messages_received']


def test_a_stopped_clock_in_timer_mode_keeps_the_inbox_bounded(
        ros_context, ntu_model, tmp_path):
    """use_sim_time, tick_mode timer, /clock stopped while the tracker keeps publishing:
    no tick drains the inbox, which keeps the newest it can use and counts the rest;
    the node's memory stays flat, and ticks resume with the clock."""
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix='/clock_test')
    node = NodeProcess(tmp_path, pose_parameters(
        ntu_model, use_sim_time=True, tick_mode='timer', tick_rate_hz=25.0, qos_depth=1000,
        **probe.topic_parameters))
    clock = probe.node.create_publisher(Clock, '/clock', 10)
    try:
        probe.connect(node, ('motion', 'diagnostics'), START_UP_S)
        player = PosePlayer(probe, 25)
        sim_ns = 5_000 * NS_PER_S
        for _ in range(TAU + 5):        # the clock runs: ticks, outputs
            sim_ns += PERIOD_NS
            clock.publish(clock_from_ns(sim_ns))
            player.good()
            probe.spin_for(0.05)
        probe.spin_until(lambda: probe.messages['motion'], 'outputs while the clock runs')
        frame = serialize_message(pose_array_from_joints(
            skeleton(25, player.stamp_ns), player.stamp_ns, SENSOR_FRAME))

        def burst(count: int) -> dict[str, str]:
            """``count`` frames at about 2 kHz, no clock; the report once the node has
            taken in all it will."""
            for sent in range(count):
                probe.publish(frame)
                if sent % 40 == 39:
                    probe.spin_for(0.02)
            return quiet_diagnostics(probe)

        burst(3000)
        first_rss = rss_mb(node.process.pid)
        outputs = len(probe.messages['motion'])
        values = burst(15000)
        grown = rss_mb(node.process.pid) - first_rss
        assert len(probe.messages['motion']) == outputs          # no tick without a clock
        received, dropped = int(values['messages_received']), int(
            values['inbox_dropped_messages'])
        assert received > 5000, values
        assert 0 < received - dropped <= 1000, values            # what one tick can use
        assert grown < 5, f'RSS grew {grown:.1f} MB over {received} held-up frames'

        for _ in range(10):             # the clock resumes: ticks take the newest frames
            sim_ns += PERIOD_NS
            clock.publish(clock_from_ns(sim_ns))
            player.good()
            probe.spin_for(0.05)
        probe.spin_until(lambda: len(probe.messages['motion']) > outputs,
                         'outputs once the clock resumes')
    finally:
        probe.close()
        assert node.stop() == 0, node.log()


def answer_delays(arrived: dict[int, float], outputs: list[tuple[int, float]]
                  ) -> list[float]:
    """For each input frame (stamp: when it reached a plain subscriber beside the node),
    how long until an output stamped at least as late came back (outputs as (stamp, when
    received)); frames never answered are left out. Measured from the arrival, not the
    publication, so that the transport's own delay of the frames queued behind a big
    message (a subscriber that does nothing at all waits too) is not the node's."""
    delays = []
    for stamp, arrival in arrived.items():
        answered = [received for out_stamp, received in outputs if out_stamp >= stamp]
        if answered:
            delays.append(min(answered) - arrival)
    return delays


#: Scheduling noise allowed on top of the big-message bound (s): a quarter of the 2-4 s
#: stall of decoding every marker, so the test still fails on that (0.25 s was passed by
#: 16 ms on a 2-core machine running the whole suite, session 22).
SCHEDULING_SLACK_S = 0.5

#: Body 0's frames between two 1000-body messages (2 s at 30 Hz).
BIG_EVERY_FRAMES = 60


def test_a_thousand_body_message_does_not_stall_body_0(
        ros_context, k4abt_model, tmp_path):
    """Body 0 at 30 Hz; every 60 frames (2 s) a 1000-body array (32 000 markers, 7 MB).
    The node reads it only up to max_bodies_per_message (16), counts the rest, and body 0
    is answered no later than one frame period plus that message's decode time beyond
    how late it is answered without the big messages (both measured from when the frames
    reach a plain subscriber beside the node, and allowing for the probe's own time to
    send)."""
    probe = Probe(ros_context, MarkerArray, input_reliable=True, prefix='/big_test')
    node = NodeProcess(tmp_path, {
        'model_path': str(k4abt_model), 'input_type': 'body_markers', 'input_qos': 'reliable',
        'qos_depth': 100, 'diagnostics_rate_hz': DIAGNOSTICS_RATE_HZ,
        **probe.topic_parameters})
    big = serialize_message(body_marker_array(
        {body: skeleton(32, 0, body) for body in range(1, 1001)}, 999 * NS_PER_S,
        SENSOR_FRAME))
    period_s = 1 / 30
    try:
        probe.connect(node, ('motion', 'diagnostics'), START_UP_S)
        stamp = 1_000 * NS_PER_S
        phases: dict[str, list[int]] = {'calm': [], 'big': []}   # body 0's stamps
        publishing: list[float] = []   # how long the probe itself took to send each big one
        arrived: dict[int, float] = {}   # body 0's frames, when the probe's own copy came

        def arrive(data: bytes) -> None:
            if len(data) < 100_000:
                frames = bodies_from_marker_array_cdr(data, 32)
                arrived[frames.bodies[0].stamp_ns] = time.monotonic()

        probe.node.create_subscription(MarkerArray, probe.input.topic_name, arrive,
                                       QoSProfile(depth=1000, reliability=Reliability.RELIABLE),
                                       raw=True)
        outputs: list[tuple[int, float]] = []   # (stamp, when received) of body 0's outputs
        probe.node.create_subscription(
            MultiDOFJointTrajectory, probe.subscriptions['motion'].topic_name,
            lambda m: outputs.append((header_fields(m.header)[0], time.monotonic())),
            QoSProfile(depth=1000))

        def play(phase: str, frames: int) -> None:
            """``frames`` of body 0; in the big phase a big message before every
            BIG_EVERY_FRAMES-th (counted in frames, not seconds, so that a slow machine
            sends as many)."""
            nonlocal stamp
            for frame in range(frames):
                if phase == 'big' and frame % BIG_EVERY_FRAMES == 0:
                    sent = time.monotonic()
                    probe.publish(big)
                    publishing.append(time.monotonic() - sent)
                stamp += round(period_s * NS_PER_S)
                probe.publish(body_marker_array({0: skeleton(32, stamp)}, stamp, SENSOR_FRAME))
                phases[phase].append(stamp)
                probe.spin_for(period_s)

        play('calm', 180)
        play('big', 3 * BIG_EVERY_FRAMES + 6)
        values = quiet_diagnostics(probe)
        assert int(values['messages_over_cap']) == 4, values   # frames 0, 60, 120, 180
        assert int(values['markers_over_cap']) == 4 * (1000 - 16) * 32, values
        decode_s = float(values['input_handling_max_ms']) / 1e3
        calm, stalled = (max(answer_delays({s: arrived[s] for s in phases[phase] if s in arrived},
                                           outputs)) for phase in ('calm', 'big'))
        # (while the probe publishes, it receives nothing: outputs are noted that late;
        # SCHEDULING_SLACK_S for a 2-core machine running other work: the node's executor
        # and worker threads and this probe share two cores, and one late wake-up costs
        # tens of ms. Decoding every marker stalled body 0 for 2-4 s.)
        assert stalled <= calm + period_s + decode_s + max(publishing) + SCHEDULING_SLACK_S, (
            stalled, calm, decode_s, publishing)
    finally:
        probe.close()
        assert node.stop() == 0, node.log()


def assert_stopped_cleanly(node: NodeProcess, rc: int, signum: int) -> None:
    """Exit 0, one INFO line saying which signal stopped it, no ERROR, no traceback."""
    log = node.log()
    assert rc == 0, log
    assert 'Traceback' not in log and '[ERROR]' not in log and '[FATAL]' not in log, log
    stops = [line for line in log.splitlines() if 'stopped by' in line]
    assert len(stops) == 1 and stops[0].startswith('[INFO]'), log
    assert signal.Signals(signum).name in stops[0], log


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_under_load_stops_the_node_cleanly(
        ros_context, ntu_model, tmp_path, signum):
    """Frames keep arriving while the signal comes: ticks publishing after the context
    is gone are no internal error."""
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix=f'/load_test_{signum}')
    node = NodeProcess(tmp_path, pose_parameters(ntu_model, **probe.topic_parameters))
    try:
        probe.connect(node, ('motion',), START_UP_S)
        player = PosePlayer(probe, 25)
        player.play_until_output(TAU)
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            player.good()
            probe.spin_for(0.002)
        node.process.send_signal(signum)
        while node.process.poll() is None and time.monotonic() < deadline + 10:
            player.good()
            probe.spin_for(0.002)
        assert_stopped_cleanly(node, node.wait(), signum)
    finally:
        probe.close()
        if node.process.poll() is None:   # (failed before the signal: leave nothing behind)
            node.process.kill()
            node.process.wait()


def wait_for_library(node: NodeProcess, name: str, timeout_s: float = 60.0) -> bool:
    """Wait until the node's process has loaded a shared library whose path holds ``name``
    (how far its start-up got, whatever the machine's speed); False if it exited."""
    maps = Path(f'/proc/{node.process.pid}/maps')
    deadline = time.monotonic() + timeout_s
    while node.process.poll() is None and time.monotonic() < deadline:
        try:
            if name in maps.read_text():
                return True
        except OSError:   # (exited meanwhile)
            break
        time.sleep(0.002)
    return False


@pytest.mark.parametrize(('signum', 'loaded', 'executable'), [
    (signal.SIGINT, 'numpy', PREDICTOR),            # the package's imports under way
    (signal.SIGTERM, '_rclpy_pybind11', PREDICTOR),  # rclpy imported
    (signal.SIGINT, 'libtorch', PREDICTOR),          # torch loading: the longest import
    (signal.SIGTERM, 'librmw_fastrtps', PREDICTOR),  # rclpy initialised: the node being built
    (signal.SIGINT, 'numpy', MANAGED_PREDICTOR),     # the managed node's console script too
    (signal.SIGTERM, 'librmw_fastrtps', MANAGED_PREDICTOR),
], ids=['SIGINT-numpy', 'SIGTERM-rclpy', 'SIGINT-torch', 'SIGTERM-rmw', 'managed-SIGINT-numpy',
        'managed-SIGTERM-rmw'])
def test_a_signal_during_start_up_stops_the_node_cleanly(ntu_model, tmp_path, signum, loaded,
                                                         executable):
    """Imports, rclpy start-up, loading the model, declaring: wherever the signal falls.
    (Before the interpreter runs the script at all, Python's own start-up is not ours.)"""
    node = NodeProcess(tmp_path, pose_parameters(ntu_model), executable)
    assert wait_for_library(node, loaded), node.log()
    node.process.send_signal(signum)
    assert_stopped_cleanly(node, node.wait(), signum)
