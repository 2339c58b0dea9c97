"""End-to-end tests of the predictor node, started as a separate process as a user does.

The node runs the installed ``predictor`` console script with a parameter file
and a tiny random-init checkpoint made here. This process plays skeleton frames
on real DDS topics (own domain id, localhost only) and records every output.
"""

import re
import signal
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseArray
from node_helpers import (
    CLASS_NAMES,
    DIAGNOSTICS_RATE_HZ,
    DIAGNOSTICS_TOPIC,
    HORIZON,
    INPUT_TOPIC,
    PERIOD_NS,
    PERIOD_S,
    RESULTS,
    SENSOR_FRAME,
    TAU,
    TIMEOUT_S,
    NodeProcess,
    PosePlayer,
    Probe,
    make_checkpoint,
    node_running_here,
    pose_parameters,
    skeleton,
)
from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import Marker, MarkerArray

from msg_adapters.action import scores_from_message
from msg_adapters.body_tracking import body_marker_array
from msg_adapters.diagnostics import ERROR, WARN, array_statuses
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.stamps import NS_PER_S, clock_from_ns, header_fields, seconds_from_duration
from msg_adapters.trajectory import motion_from_trajectory
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.data.layouts import get_layout
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.contract import WARNING_THROTTLE_S


@pytest.fixture(scope='module')
def ntu_checkpoint(tmp_path_factory) -> Path:
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25')


@pytest.fixture(scope='module')
def pose_node(ros_context, ntu_checkpoint, tmp_path_factory):
    node = NodeProcess(tmp_path_factory.mktemp('pose_node'), pose_parameters(ntu_checkpoint))
    probe = Probe(ros_context, PoseArray, input_reliable=True)
    try:
        probe.connect(node, (*RESULTS, 'diagnostics'))
        yield PosePlayer(probe, 25), node
    finally:
        probe.close()
        exit_code = node.stop()
    assert exit_code == 0, node.log()


def assert_all_finite(probe: Probe) -> None:
    """Nothing non-finite was ever published."""
    for msg in probe.messages['motion']:
        assert np.isfinite(motion_from_trajectory(msg).future).all()
    for msg in probe.messages['scores']:
        assert np.isfinite(scores_from_message(msg)).all()


def test_outputs_follow_the_contract_and_equal_the_core(pose_node, ntu_checkpoint):
    player, _ = pose_node
    probe = player.probe
    core = PredictorCore(ModelRunner.from_checkpoint(ntu_checkpoint), CoreConfig())
    player.restart()
    first = len(probe.messages['motion'])
    expected = []
    for _ in range(TAU + 3):
        stamp = player.good()
        core.push(0, Frame(stamp, skeleton(25, stamp), SENSOR_FRAME))
        prediction = core.step(0)
        if prediction is not None:  # wait for each output, so that no frame is skipped
            expected.append(prediction)
            probe.spin_until(lambda s=stamp: s in probe.trajectory_stamps(), f'output {stamp}')
    assert len(expected) == 4
    probe.spin_until(lambda: all(len(probe.messages[k]) >= first + 4 for k in RESULTS),
                     'labels, scores and markers of every prediction')
    for want, trajectory, label, scores, markers in zip(
            expected, *(probe.messages[k][first:] for k in RESULTS), strict=True):
        motion = motion_from_trajectory(trajectory)
        assert (motion.stamp_ns, motion.frame_id) == (want.stamp_ns, SENSOR_FRAME)
        assert motion.joint_names == get_layout('ntu-25').joint_names
        assert motion.future.shape == (HORIZON, 25, 3)
        assert [seconds_from_duration(p.time_from_start) for p in trajectory.points] == \
            pytest.approx([PERIOD_S * (k + 1) for k in range(HORIZON)])
        np.testing.assert_allclose(motion.future, want.future, atol=1e-5)
        assert label.data == want.label and label.data in CLASS_NAMES
        np.testing.assert_allclose(scores_from_message(scores), want.scores, atol=1e-6)
        assert scores_from_message(scores).sum() == pytest.approx(1.0, abs=1e-5)
        assert markers.markers[0].action == Marker.DELETEALL
        assert [m.type for m in markers.markers[1:]] == [Marker.LINE_LIST] * (1 + HORIZON)
        assert {header_fields(m.header) for m in markers.markers} == {
            (want.stamp_ns, SENSOR_FRAME)}
    assert_all_finite(probe)


def test_diagnostics_report_rate_latency_and_counters(pose_node):
    player, _ = pose_node
    player.play_until_output(TAU)
    values = player.probe.settled_diagnostics()
    assert float(values['inference_latency_p50_ms']) > 0
    assert float(values['inference_latency_p99_ms']) >= float(values['inference_latency_p50_ms'])
    assert int(values['inferences']) >= 1
    assert int(values['frames_accepted']) >= TAU
    assert values['buffer_fill_body_0'] == '1.00'
    player.play_until_output(1)
    assert float(player.probe.settled_diagnostics()['input_rate_hz']) > 0


def _bad(joints: Callable[[np.ndarray], np.ndarray]):
    """A bad frame made by changing the joints of the next good one."""
    def make(player: PosePlayer) -> None:
        stamp = player.stamp_ns + PERIOD_NS
        player.send(joints(skeleton(25, stamp)), stamp)
    return make


def _at_stamp(offset_ns: Callable[[PosePlayer], int]):
    """A good skeleton at a bad stamp, from which the player's clock continues."""
    def make(player: PosePlayer) -> None:
        player.stamp_ns = offset_ns(player)
        player.send(skeleton(25, player.stamp_ns), player.stamp_ns)
    return make


def _new_frame_id(player: PosePlayer) -> None:
    player.frame_id = 'another_camera'
    player.good()


def _with_nan(joints: np.ndarray) -> np.ndarray:
    joints[3, 1] = np.nan
    return joints


def _overflowing_stamp(player: PosePlayer, nanosec: int = 1_500_000_000) -> None:
    """A good skeleton stamped sec = INT32_MAX, nanosec >= 1e9: no time a Time can be."""
    msg = pose_array_from_joints(skeleton(25, player.stamp_ns), player.stamp_ns, SENSOR_FRAME)
    msg.header.stamp = Time(sec=2**31 - 1, nanosec=nanosec)
    player.probe.publish(msg)


BAD_INPUTS = {
    'rejected_joint_count': _bad(lambda j: j[:-1]),
    'rejected_non_finite': _bad(_with_nan),
    'rejected_empty': _bad(lambda j: j[:0]),
    'rejected_absurd': _bad(lambda j: j + 1000.0),
    'rejected_stamp_zero': lambda player: player.send(skeleton(25, 0), 0),
    'rejected_untracked': _bad(np.zeros_like),
    'rejected_stamp_invalid': _overflowing_stamp,
    # Within max_gap_s (0.5 s) of the newest stamp: dropped, the player's clock unbent.
    'rejected_stamp_late': lambda player: player.send(
        skeleton(25, player.stamp_ns), player.stamp_ns - 10 * PERIOD_NS),
    'rejected_stamp_repeat': _at_stamp(lambda p: p.stamp_ns),
    'resets_stamp_backwards': _at_stamp(lambda p: p.stamp_ns - 2 * NS_PER_S),
    'resets_gap': _at_stamp(lambda p: p.stamp_ns + NS_PER_S),
    'resets_frame_id_changed': _new_frame_id,
    # Bytes published as they are: DDS delivers them, the node reads them raw.
    'undecodable_messages': lambda player: player.probe.publish(b'\x00\x01\x00\x00' + bytes(6)),
}


@pytest.mark.parametrize('counter', BAD_INPUTS)
def test_bad_input_is_counted_and_output_resumes(pose_node, counter):
    player, node = pose_node
    probe = player.probe
    player.play_until_output(TAU)  # a full buffer, whatever earlier tests did
    before = probe.settled_diagnostics()
    first = len(probe.messages['motion'])
    BAD_INPUTS[counter](player)
    resumed = player.play_until_output(TAU)
    after = probe.settled_diagnostics()
    counters = [key for key in before
                if key.startswith(('rejected_', 'resets', 'undecodable_messages',
                                   'internal_errors'))]
    expected = dict.fromkeys(counters, 0) | {counter: 1}
    if counter.startswith('resets_'):
        expected['resets'] = 1
    assert {key: int(after[key]) - int(before[key]) for key in counters} == expected
    assert int(after['warnings']) > int(before['warnings'])
    assert node.process.poll() is None, node.log()
    assert resumed in probe.trajectory_stamps()[first:]
    assert_all_finite(probe)


def test_a_dozen_overflowing_stamps_are_rejected_and_the_node_goes_on(pose_node):
    """The stamps that once killed the tick thread for good, 33 ms apart as a tracker sends."""
    player, node = pose_node
    probe = player.probe
    player.play_until_output(TAU)
    before = probe.settled_diagnostics()
    for k in range(12):
        _overflowing_stamp(player, 1_000_000_000 + k * 33_000_000)
        probe.spin_for(0.033)
    resumed = player.play_until_output(TAU)
    after = probe.settled_diagnostics()
    assert int(after['rejected_stamp_invalid']) - int(before['rejected_stamp_invalid']) == 12
    assert after['internal_errors'] == before['internal_errors'] == '0'
    assert resumed in probe.trajectory_stamps()
    reports = len(probe.messages['diagnostics'])
    probe.spin_until(lambda: len(probe.messages['diagnostics']) >= reports + 2,
                     'diagnostics still coming')
    assert 'Traceback' not in node.log()


def test_warning_level_on_bad_input(pose_node):
    player, _ = pose_node
    probe = player.probe
    seen = len(probe.messages['diagnostics'])
    BAD_INPUTS['rejected_non_finite'](player)
    probe.spin_until(lambda: len(probe.messages['diagnostics']) > seen + 1, 'two reports')
    levels = [status.level for msg in probe.messages['diagnostics'][seen:]
              for status in array_statuses(msg)[1]]
    assert WARN in levels


def test_a_flood_of_one_bad_input_hides_no_other_in_the_log(pose_node):
    """Warnings are throttled per reason: one NaN warning, yet the joint-count one is logged."""
    player, node = pose_node
    probe = player.probe
    player.play_until_output(TAU)
    before = probe.settled_diagnostics()
    probe.spin_for(WARNING_THROTTLE_S)  # earlier tests' warnings are out of the throttle period
    logged = len(node.log())
    for _ in range(10):
        BAD_INPUTS['rejected_non_finite'](player)
    BAD_INPUTS['rejected_joint_count'](player)
    for _ in range(10):
        BAD_INPUTS['rejected_non_finite'](player)
    after = probe.settled_diagnostics()
    assert int(after['warnings']) - int(before['warnings']) == 21  # every one counted
    log = node.log()[logged:]
    assert log.count('rejected a frame of body 0: non_finite') == 1, log
    assert log.count('rejected a frame of body 0: joint_count') == 1, log


def test_latest_frame_wins_and_every_frame_is_accounted(pose_node):
    player, _ = pose_node
    probe = player.probe
    player.play_until_output(TAU)
    before = probe.settled_diagnostics()
    first = len(probe.messages['motion'])
    burst = 30
    newest = player.play_until_output(burst)
    after = probe.settled_diagnostics()
    inferences = int(after['inferences']) - int(before['inferences'])
    skipped = int(after['skipped_frames']) - int(before['skipped_frames'])
    assert int(after['frames_accepted']) - int(before['frames_accepted']) == burst
    assert inferences + skipped == burst
    assert len(probe.messages['motion']) - first == inferences
    assert probe.trajectory_stamps()[-1] == newest


@pytest.fixture(scope='module')
def k4abt_checkpoint(tmp_path_factory) -> Path:
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'k4abt.pt', 'k4abt-32')


def test_two_bodies_from_body_markers_on_their_own_topics(ros_context, k4abt_checkpoint,
                                                          tmp_path):
    """Body-tracking markers, default (best-effort) input QoS, tick_mode timer.

    Once body 3 is gone long enough for the core to forget it, so are its publishers.
    """
    probe = Probe(ros_context, MarkerArray, input_reliable=False, prefix='/markers_test',
                  body_suffixes=('', '/body_3'))
    node = NodeProcess(tmp_path, {'model_path': str(k4abt_checkpoint),
                                  'input_type': 'body_markers', 'tick_mode': 'timer',
                                  'tick_rate_hz': 50.0, 'diagnostics_rate_hz': DIAGNOSTICS_RATE_HZ,
                                  **probe.topic_parameters})
    try:
        probe.connect(node, ('motion', 'diagnostics'))
        stamp = 1_000 * NS_PER_S

        def next_frame() -> MarkerArray:
            """The driver's array of bodies 0 and 3 one period after the previous one."""
            nonlocal stamp
            stamp += PERIOD_NS
            return body_marker_array({body: skeleton(32, stamp, body) for body in (0, 3)},
                                     stamp, SENSOR_FRAME)

        deadline = time.monotonic() + 20.0
        while not all(probe.messages[kind + '/body_3'] for kind in RESULTS):
            assert time.monotonic() < deadline, f'no outputs of body 3:\n{node.log()}'
            probe.publish(next_frame())
            probe.spin_for(0.02)
        for suffix, body in (('', 0), ('/body_3', 3)):
            motion = motion_from_trajectory(probe.messages['motion' + suffix][-1])
            assert motion.frame_id == SENSOR_FRAME
            assert motion.future.shape == (HORIZON, 32, 3)
            # Each body's prediction stays near that body (bodies stand 3 m apart in x).
            assert abs(motion.future[..., 0].mean() - body) < 1.5
            assert probe.messages['action' + suffix][-1].data in CLASS_NAMES
            assert all(f'body_{body}' in m.ns for m in probe.messages['markers' + suffix][-1]
                       .markers)

        msg = next_frame()
        msg.markers = [m for m in msg.markers if m.id != 305]  # body 3 lacks joint 5
        probe.publish(msg)
        probe.spin_until(lambda: probe.statuses() and int(
            probe.statuses()[-1]['body_issue_missing_joints']) == 1, 'the missing joint counted')
        probe.spin_until(lambda: stamp in probe.trajectory_stamps(),
                         'body 0 predicting on the frame where body 3 is incomplete')
        assert stamp not in probe.trajectory_stamps('motion/body_3')
        assert_all_finite(probe)

        # Body 0 alone from now on, in steps short of max_gap_s: once the core forgets
        # body 3 (forget_after_s, 10 s of stamps) its publishers go, body 0's stay.
        body_3_publishers = [probe.subscriptions[kind + '/body_3'] for kind in RESULTS]
        deadline = time.monotonic() + 20.0
        while any(s.get_publisher_count() for s in body_3_publishers):
            assert time.monotonic() < deadline, f'body 3 publishers never went:\n{node.log()}'
            stamp += 10 * PERIOD_NS
            probe.publish(body_marker_array({0: skeleton(32, stamp)}, stamp, SENSOR_FRAME))
            probe.spin_for(0.02)
        assert all(probe.subscriptions[kind].get_publisher_count() == 1 for kind in RESULTS)
    finally:
        probe.close()
        assert node.stop(signal.SIGINT) == 0, node.log()


def test_tau_and_horizon_differing_from_the_checkpoint_stop_start_up(ntu_checkpoint, tmp_path):
    node = NodeProcess(tmp_path, pose_parameters(ntu_checkpoint, tau=TAU + 2,
                                                 horizon=HORIZON + 1))
    assert node.wait() == 1
    log = node.log()
    assert re.search(rf'tau\D*{TAU}\D+{TAU + 2}\b', log), log
    assert re.search(rf'horizon\D*{HORIZON}\D+{HORIZON + 1}\b', log), log


def test_invalid_parameter_stops_start_up(ntu_checkpoint, tmp_path):
    node = NodeProcess(tmp_path, pose_parameters(ntu_checkpoint, input_type='kinect'))
    assert node.wait() == 1
    assert "input_type must be one of ('pose_array', 'body_markers') (got 'kinect')" in \
        node.log()


def test_use_sim_time_stamps_diagnostics_and_sigterm_exits_0(ros_context, ntu_checkpoint,
                                                             tmp_path):
    """(SIGINT is how the other tests stop their nodes, asserting exit code 0.)"""
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix='/sim_test')
    node = NodeProcess(tmp_path, pose_parameters(ntu_checkpoint, use_sim_time=True,
                                                 **probe.topic_parameters))
    clock = probe.node.create_publisher(Clock, '/clock', 10)
    sim_ns = 5_000 * NS_PER_S
    try:
        probe.connect(node, ('diagnostics',))
        deadline = time.monotonic() + TIMEOUT_S
        while not any(array_statuses(msg)[0] == sim_ns for msg in probe.messages['diagnostics']):
            assert time.monotonic() < deadline, 'no diagnostics stamped with the simulated time'
            clock.publish(clock_from_ns(sim_ns))  # again: the first may precede matching
            probe.spin_for(0.1)
    finally:
        probe.close()
    assert node.stop(signal.SIGTERM) == 0, node.log()
    assert 'Traceback' not in node.log()


@pytest.fixture
def node_in_this_process(ntu_checkpoint, tmp_path):
    """The predictor on the tiny model, in this process, on topics of its own."""
    prefix = '/fault_test'
    topics = {param: prefix + topic for param, topic in
              [('input_topic', INPUT_TOPIC), ('diagnostics_topic', DIAGNOSTICS_TOPIC),
               *((param, topic) for param, topic, _ in RESULTS.values())]}
    params_file = tmp_path / 'predictor.yaml'
    params_file.write_text(yaml.safe_dump({'predictor': {'ros__parameters': {
        **pose_parameters(ntu_checkpoint), **topics}}}))
    with node_running_here(params_file) as node:
        yield node, prefix


def test_an_exception_inside_ticks_is_counted_and_the_node_keeps_publishing(
        ros_context, node_in_this_process, monkeypatch, capfd):
    node, prefix = node_in_this_process
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix=prefix)
    failures = {'left': 6}
    real_infer = ModelRunner.infer

    def failing_infer(runner, windows):
        if failures['left'] > 0:
            failures['left'] -= 1
            raise RuntimeError('injected inference failure')
        return real_infer(runner, windows)

    monkeypatch.setattr(ModelRunner, 'infer', failing_infer)
    try:
        probe.spin_until(lambda: probe.input.get_subscription_count() >= 1 and all(
            s.get_publisher_count() >= 1 for s in probe.subscriptions.values()),
            'the in-process node to connect')
        player = PosePlayer(probe, 25)
        deadline = time.monotonic() + 4 * TIMEOUT_S
        while failures['left'] > 0:     # each failure starts the buffer afresh: refill it
            assert time.monotonic() < deadline, 'fewer than six failed ticks'
            player.good()
            probe.spin_for(0.05)
        reports = len(probe.messages['diagnostics'])
        probe.spin_until(lambda: len(probe.messages['diagnostics']) >= reports + 2,
                         'diagnostics after the failures')
        levels = [status.level for msg in probe.messages['diagnostics']
                  for status in array_statuses(msg)[1]]
        assert ERROR in levels
        assert probe.messages['motion'] == []
        resumed = player.play_until_output(TAU)   # the failed ticks' buffer started afresh
        assert resumed in probe.trajectory_stamps()
        values = probe.settled_diagnostics()
        assert values['internal_errors'] == '6'
        assert probe.statuses()[-1]['internal_errors'] == '6'
        assert_all_finite(probe)
    finally:
        probe.close()
    log = capfd.readouterr().err
    assert log.count('injected inference failure') >= 2, log    # logged, ...
    assert log.count('Traceback') == 1, log                      # ... the traceback once
