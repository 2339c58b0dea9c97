"""In-process tests of the predictor node's building blocks (no node process, no DDS traffic)."""

import os
import signal
import threading
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
import rclpy
import yaml
from bag_helpers import REPO
from geometry_msgs.msg import PoseArray
from node_helpers import HORIZON, PERIOD_NS, TAU, make_checkpoint, skeleton
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float32MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters.action import label_message, scores_message
from msg_adapters.body_tracking import MISSING_JOINTS, BodyIssue, body_marker_array
from msg_adapters.bounds import bounds_from_message
from msg_adapters.diagnostics import WARN
from msg_adapters.markers import SkeletonMarkerStyle, skeleton_markers
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.topics import qos_profile
from msg_adapters.trajectory import trajectory_from_motion
from ngc_ros.cli import clean_stop
from ngc_ros.cli.predictor import main as predictor_main
from ngc_ros.cli.predictor import spin_until_stopped
from ngc_ros.core.predictor_core import Frame
from ngc_ros.data.layouts import get_layout
from ngc_ros.node.parameters import declare_parameters
from ngc_ros.node.prediction_publisher import PredictionPublisher
from ngc_ros.node.worker import FrameInbox
from ngc_ros.pipeline.diagnostics import DiagnosticsReporter, InboxStats, LatencyWindow
from ngc_ros.pipeline.inputs import DecodedInput, input_decoder
from ngc_ros.pipeline.outputs import OutputTopics, PredictionOutputs, body_topic
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError
from ngc_ros.pipeline.tick import PredictionPipeline, build_core

PARAMS_YAML = REPO / 'params' / 'predictor.yaml'


@pytest.fixture(scope='module')
def context():
    context = Context()
    rclpy.init(context=context, domain_id=1 + (os.getpid() + 50) % 100)
    yield context
    rclpy.shutdown(context=context)


def node_with(context: Context, tmp_path: Path, overrides: dict) -> rclpy.node.Node:
    """A plain node named like the predictor, started with a parameter file."""
    params_file = tmp_path / 'params.yaml'
    params_file.write_text(yaml.safe_dump({'predictor': {'ros__parameters': overrides}}))
    return rclpy.create_node('predictor', context=context, cli_args=[
        '--ros-args', '--params-file', str(params_file)])


class TestParameters:
    def test_yaml_documents_every_parameter_with_the_code_default(self):
        documented = yaml.safe_load(PARAMS_YAML.read_text())['predictor']['ros__parameters']
        defaults = {spec.name: spec.default for spec in fields(PredictorParameters)}
        assert {name: tuple(v) if isinstance(v, list) else v
                for name, v in documented.items()} == defaults

    def test_defaults_are_valid(self):
        assert PredictorParameters().problems() == []

    def test_every_invalid_value_is_named(self):
        problems = PredictorParameters(input_type='kinect', tick_rate_hz=0.0, tau=-1,
                                       joint_aliases=('a-b',), action_topic='/human action',
                                       markers_topic='', up_axis='Z',
                                       handedness='ambi').problems()
        assert [p.split(' ', 1)[0] for p in problems] == [  # in declaration order
            'input_type', 'joint_aliases', 'up_axis', 'handedness', 'tau', 'tick_rate_hz',
            'action_topic', 'markers_topic']
        assert "input_type must be one of ('pose_array', 'body_markers') (got 'kinect')" in problems

    def test_alias_map(self):
        aliases = PredictorParameters(joint_aliases=('PELVIS:SpineBase', 'NECK:Neck'))
        assert aliases.alias_map() == {'PELVIS': 'SpineBase', 'NECK': 'Neck'}

    def test_declared_from_a_parameter_file(self, context, tmp_path):
        node = node_with(context, tmp_path, {
            'input_type': 'body_markers', 'joint_aliases': ['PELVIS:SpineBase'],
            'tick_rate_hz': 30.0, 'publish_markers': False, 'up_axis': '-y',
            'handedness': 'left'})
        try:
            params = declare_parameters(node, pytest.fail, pytest.fail)
            assert (params.input_type, params.joint_aliases, params.tick_rate_hz,
                    params.publish_markers, params.input_topic) == (
                'body_markers', ('PELVIS:SpineBase',), 30.0, False, '/human/skeleton')
            assert (params.up_axis, params.handedness) == ('-y', 'left')
            refused = node.set_parameters([Parameter('tick_rate_hz', value=10.0)])
            assert not refused[0].successful
        finally:
            node.destroy_node()

    def test_a_runtime_set_goes_through_the_schema(self, context, tmp_path):
        """Read-only parameters are refused by rclpy (their descriptor says so and why);
        a settable one is checked by the schema (out of range: the start-up line) and,
        once set, the whole validated set reaches the node; use_sim_time stays rclpy's."""
        node = node_with(context, tmp_path, {})
        changed = []
        try:
            declare_parameters(node, pytest.fail, changed.append)
            fixed, tiny, dwell, sim_time = node.set_parameters([
                Parameter('tick_rate_hz', value=10.0),
                Parameter('diagnostics_rate_hz', value=1e-12),
                Parameter('label_dwell_s', value=0.25),
                Parameter('use_sim_time', value=True)])
            assert not fixed.successful and 'read-only' in fixed.reason
            assert not tiny.successful
            assert tiny.reason == 'diagnostics_rate_hz must be in [0.001, 1000] Hz (got 1e-12)'
            assert dwell.successful and sim_time.successful
            assert [params.label_dwell_s for params in changed] == [0.25]
            assert changed[0].diagnostics_rate_hz == 1.0   # the refused set changed nothing
            assert node.get_parameter('tick_rate_hz').value == 25.0
            qos_depth = node.describe_parameters(['qos_depth'])[0]
            assert qos_depth.read_only and 'QoS are made at start-up' in \
                qos_depth.additional_constraints
            assert '[1, 10000]' in qos_depth.description
            assert not node.describe_parameters(['publish_markers'])[0].read_only
        finally:
            node.destroy_node()

    def test_empty_list_in_the_file_is_no_aliases(self, context, tmp_path):
        node = node_with(context, tmp_path, {'joint_aliases': []})
        try:
            assert declare_parameters(node, pytest.fail, pytest.fail).joint_aliases == ()
        finally:
            node.destroy_node()

    def test_torch_threads_still_sets_inference_threads_and_warns(self, context, tmp_path):
        node = node_with(context, tmp_path, {'torch_threads': 2})
        warnings = []
        try:
            assert declare_parameters(node, warnings.append, pytest.fail).inference_threads == 2
            assert len(warnings) == 1 and 'torch_threads is deprecated' in warnings[0]
        finally:
            node.destroy_node()

    @pytest.mark.parametrize(('overrides', 'match'), [
        ({'tick_rate_hz': 30}, r'tick_rate_hz has the wrong type.*e\.g\. 30\.0'),
        ({'torch_threads': 2, 'inference_threads': 3}, 'torch_threads .* disagree'),
        ({'tick_mode': 'sometimes'}, r"tick_mode must be one of .* \(got 'sometimes'\)"),
        ({'up_axis': True}, r"up_axis has the wrong type.*write up_axis: 'y'"),  # a bare y
    ])
    def test_bad_values_stop_start_up(self, context, tmp_path, overrides, match):
        node = node_with(context, tmp_path, overrides)
        try:
            with pytest.raises(StartupError, match=match):
                declare_parameters(node, pytest.fail, pytest.fail)
        finally:
            node.destroy_node()


@pytest.fixture(scope='module')
def checkpoint(tmp_path_factory) -> Path:
    """The tiny ntu-25 checkpoint, calibrated for bounds as a real one is."""
    return make_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt', 'ntu-25', bounds=True)


class TestBuildCore:
    def test_builds_the_core_of_the_checkpoint(self, checkpoint):
        core = build_core(PredictorParameters(model_path=str(checkpoint), tau=TAU))
        assert (core.tau, core.horizon, core.input_joints) == (TAU, HORIZON, 25)

    def test_joint_aliases_map_input_names_onto_model_names(self, checkpoint):
        """'input:model' entries, as documented in params/predictor.yaml and CoreConfig."""
        k4abt = get_layout('k4abt-32').joint_names
        ntu = get_layout('ntu-25').joint_names
        same_place = dict(zip(k4abt, ntu, strict=False))  # any complete 1:1 naming will do
        core = build_core(PredictorParameters(
            model_path=str(checkpoint), input_layout='k4abt-32',
            joint_aliases=tuple(f'{src}:{dst}' for src, dst in same_place.items())))
        assert core.input_joints == 32
        for k in range(TAU):
            joints = skeleton(32, PERIOD_NS * (k + 1))
            assert core.push(0, Frame(PERIOD_NS * (k + 1), joints, 'cam')).accepted
        np.testing.assert_allclose(core.window(0)[-1], joints[:25])

    def test_an_alias_overrides_a_synthesised_joint_and_leaves_the_others(self, checkpoint):
        coco = get_layout('coco-17')
        ntu = get_layout('ntu-25')
        core = build_core(PredictorParameters(model_path=str(checkpoint), input_layout='coco-17',
                                              joint_aliases=('left_wrist:HandLeft',)))
        assert core.input_joints == 17
        for k in range(TAU):
            joints = skeleton(17, PERIOD_NS * (k + 1))
            assert core.push(0, Frame(PERIOD_NS * (k + 1), joints, 'cam')).accepted
        window = core.window(0)[-1]
        np.testing.assert_array_equal(window[ntu.index('HandLeft')],
                                      joints[coco.index('left_wrist')])
        np.testing.assert_allclose(window[ntu.index('SpineBase')], (
            joints[coco.index('left_hip')] + joints[coco.index('right_hip')]) / 2)
        wrist, elbow = joints[coco.index('right_wrist')], joints[coco.index('right_elbow')]
        np.testing.assert_allclose(window[ntu.index('HandRight')], wrist + 0.3 * (wrist - elbow))

    def test_only_the_joints_the_model_is_made_from_must_be_finite(self, checkpoint):
        coco = get_layout('coco-17')
        core = build_core(PredictorParameters(model_path=str(checkpoint), input_layout='coco-17'))
        joints = skeleton(17, PERIOD_NS)
        joints[coco.index('nose')] = np.nan        # the map never reads the nose
        assert core.push(0, Frame(PERIOD_NS, joints, 'cam')).accepted
        joints[coco.index('left_ear')] = np.nan    # the head is made from the ears
        assert core.push(0, Frame(2 * PERIOD_NS, joints, 'cam')).reason == 'non_finite'

    def test_a_tracker_without_a_joint_the_model_needs_is_refused_naming_it(self, tmp_path):
        k4abt_model = make_checkpoint(tmp_path / 'k4abt.pt', 'k4abt-32')
        with pytest.raises(StartupError) as error:
            build_core(PredictorParameters(model_path=str(k4abt_model), input_layout='coco-17'))
        message = str(error.value)
        assert "cannot map layout 'coco-17' onto 'k4abt-32': no source for PELVIS" in message
        missing = message.split('no source for ', 1)[1].split(', ')
        assert missing == list(get_layout('k4abt-32').joint_names)   # no table: by name

    @pytest.mark.parametrize(('changes', 'match'), [
        ({'tau': TAU + 1}, rf'tau\D*{TAU}\D+{TAU + 1}'),
        ({'horizon': HORIZON + 2}, rf'horizon\D*{HORIZON}\D+{HORIZON + 2}'),
        ({'input_layout': 'nope'}, "unknown joint layout 'nope'"),
        ({'input_layout': 'coco-17', 'joint_aliases': ('left_pinky:HandLeft',)},
         r"onto 'ntu-25': no source for HandLeft \(as 'left_pinky'\)$"),
        ({'up_axis': '-q'}, 'up_axis must be one of'),
        ({'model_path': '/no/such/model.pt'}, 'not found'),
    ])
    def test_misfit_is_a_startup_error(self, checkpoint, changes, match):
        params = PredictorParameters(**{'model_path': str(checkpoint), **changes})
        with pytest.raises(StartupError, match=match):
            build_core(params)


def test_qos_profiles():
    assert qos_profile('sensor_data', 5).reliability == ReliabilityPolicy.BEST_EFFORT
    reliable = qos_profile('reliable', 7)
    assert (reliable.reliability, reliable.depth) == (ReliabilityPolicy.RELIABLE, 7)
    with pytest.raises(ValueError, match='QoS must be one of'):
        qos_profile('fast', 5)


def test_body_topic_rule():
    assert body_topic('/human/action', 0) == '/human/action'
    assert body_topic('/human/action', 3) == '/human/action/body_3'


class TestInputDecoding:
    def test_pose_array_is_body_0(self):
        decoder = input_decoder('pose_array', 25, 16)
        joints = np.arange(75.0).reshape(25, 3)
        decoded = decoder.decode(pose_array_from_joints(joints, 7, 'cam'))
        assert decoder.msg_type is PoseArray and decoded.issues == ()
        [(body_id, frame)] = decoded.frames
        assert (body_id, frame.stamp_ns, frame.frame_id) == (0, 7, 'cam')
        np.testing.assert_array_equal(frame.joints, joints)

    def test_body_markers_with_an_incomplete_body(self):
        decoder = input_decoder('body_markers', 32, 16)
        msg = body_marker_array({1: np.zeros((32, 3)), 2: np.ones((31, 3))}, 7, 'cam')
        decoded = decoder.decode(msg)
        assert decoder.msg_type is MarkerArray
        assert [body for body, _ in decoded.frames] == [1]
        assert [(i.body_id, i.reason, i.joints) for i in decoded.issues] == [
            (2, MISSING_JOINTS, (31,))]

    def test_unknown_input_type(self):
        with pytest.raises(ValueError, match='input_type must be one of'):
            input_decoder('kinect', 32, 16)


def test_frame_inbox_hands_over_in_order_and_counts():
    inbox = FrameInbox(capacity=8)
    first, second = DecodedInput([]), DecodedInput([])
    inbox.put(first, 0.001)
    inbox.put(second, 0.003)
    assert inbox.drain() == [first, second]
    assert inbox.drain() == []
    assert inbox.messages_received == 2
    stats = inbox.stats()
    assert stats.dropped_messages == 0 and stats.handling.max_ms == pytest.approx(3.0)


def test_frame_inbox_keeps_the_newest_it_can_hold_and_counts_the_rest():
    """No tick for a while (a timer on a stopped /clock): the inbox stays at its capacity,
    dropping the oldest, and is empty again once a tick drains it."""
    inbox = FrameInbox(capacity=5)
    messages = [DecodedInput([], undecodable=str(k)) for k in range(12)]
    for message in messages:
        inbox.put(message, 0.0)
        assert len(inbox) <= 5
    assert inbox.stats().dropped_messages == 7 and inbox.messages_received == 12
    assert inbox.drain() == messages[-5:]
    assert len(inbox) == 0


def test_latency_window_percentiles():
    window = LatencyWindow(size=4)
    assert window.percentiles() is None
    for seconds in (1.0, 0.001, 0.002, 0.003, 0.004):  # the first falls out of the window
        window.add(seconds)
    summary = window.percentiles()
    assert (summary.p50_ms, summary.max_ms, summary.count) == (
        pytest.approx(2.5), pytest.approx(4.0), 4)



class TestPredictionPipeline:
    @pytest.fixture
    def pipeline(self, checkpoint):
        self.warnings = []
        return PredictionPipeline(build_core(PredictorParameters(model_path=str(checkpoint))),
                                  lambda reason, text: self.warnings.append((reason, text)))

    @staticmethod
    def frames(*stamps: int, joint_count: int = 25) -> list[DecodedInput]:
        """One decoded message per stamp of body 0."""
        return [DecodedInput([(0, Frame(s, skeleton(joint_count, s), 'cam'))]) for s in stamps]

    def test_fills_then_predicts_the_newest_frame(self, pipeline):
        stamps = [PERIOD_NS * (k + 1) for k in range(TAU + 3)]
        for stamp in stamps[:TAU - 1]:
            assert pipeline.tick(self.frames(stamp)) == []
        [prediction] = pipeline.tick(self.frames(stamps[TAU - 1]))
        assert prediction.stamp_ns == stamps[TAU - 1]
        [newest] = pipeline.tick(self.frames(*stamps[TAU:]))  # three frames, one inference
        assert newest.stamp_ns == stamps[-1]
        assert pipeline.counters.skipped_frames == 2
        assert pipeline.latency.percentiles().p50_ms > 0
        assert self.warnings == [] and pipeline.counters.warnings == 0

    def test_without_a_clock_no_latency_is_measured(self, checkpoint):
        pipeline = PredictionPipeline(build_core(PredictorParameters(model_path=str(checkpoint))),
                                      clock=None)
        predictions = [p for k in range(TAU + 2)
                       for p in pipeline.tick(self.frames(PERIOD_NS * (k + 1)))]
        assert len(predictions) == 3 and pipeline.core.stats.inferences == 3
        assert pipeline.latency.percentiles() is None

    def test_bad_input_is_counted_and_warned(self, pipeline):
        issue = BodyIssue(4, MISSING_JOINTS, (5,))
        assert pipeline.tick([DecodedInput([], (issue,)), *self.frames(7, joint_count=24)]) == []
        assert pipeline.counters.body_issues == {MISSING_JOINTS: 1}
        assert pipeline.core.stats.rejected == {'joint_count': 1}
        assert pipeline.counters.warnings == 2
        assert self.warnings == [
            ('body_issue_missing_joints',
             'body-tracking input left out body 4: missing joints (joints [5])'),
            ('rejected_joint_count', 'rejected a frame of body 0: joint_count')]

    def test_warning_reasons_are_the_diagnostics_counters(self, pipeline):
        """Each warning's reason key names the diagnostics value it counts in."""
        stamps = [PERIOD_NS * (k + 1) for k in range(TAU)]
        issue = BodyIssue(4, MISSING_JOINTS, (5,))
        pipeline.tick([DecodedInput([], (issue,)), *self.frames(*stamps, stamps[-1], 0)])
        reasons = [reason for reason, _ in self.warnings]
        assert reasons == ['body_issue_missing_joints', 'rejected_stamp_repeat',
                           'rejected_stamp_zero']
        status = DiagnosticsReporter('predictor', 'input', 0.0).report(
            1.0, 1, pipeline.state(), pipeline.latency)
        values = {kv.key: kv.value for kv in status.values}
        assert [values[reason] for reason in reasons] == ['1', '1', '1']

    def test_cut_messages_and_dropped_inbox_messages_are_reported(self, pipeline):
        """A message cut at the body cap and messages the inbox dropped: counted, WARN,
        beside the input handling time."""
        pipeline.tick([DecodedInput([], markers_over_cap=96)])
        assert [reason for reason, _ in self.warnings] == ['messages_over_cap']
        handling = LatencyWindow()
        handling.add(0.05)
        status = DiagnosticsReporter('predictor', 'input', 0.0).report(
            1.0, 3, pipeline.state(), pipeline.latency,
            InboxStats(dropped_messages=2, handling=handling.percentiles()))
        values = {kv.key: kv.value for kv in status.values}
        assert (values['messages_over_cap'], values['markers_over_cap'],
                values['inbox_dropped_messages']) == ('1', '96', '2')
        assert values['input_handling_max_ms'] == '50.00'
        assert status.level == bytes([WARN]) and status.message.startswith('3 input problems')


@pytest.fixture(scope='module')
def prediction(checkpoint):
    """A prediction of body 3 in frame 'cam'."""
    core = build_core(PredictorParameters(model_path=str(checkpoint)))
    for k in range(TAU):
        stamp = PERIOD_NS * (k + 1)
        core.push(3, Frame(stamp, skeleton(25, stamp), 'cam'))
    return core.step(3)


class TestPredictionOutputs:
    """The messages the node publishes and offline replay writes for one prediction."""

    def test_each_output_on_its_body_topic_as_the_adapters_build_it(self, checkpoint,
                                                                    prediction):
        params = PredictorParameters(model_path=str(checkpoint), marker_lifetime_s=0.25)
        edges = get_layout('ntu-25').edges()
        messages = list(PredictionOutputs.from_parameters(params, edges).messages(prediction))
        p = prediction
        assert [(topic, msg_type) for topic, msg_type, _ in messages] == [
            ('/human/predicted_motion/body_3', MultiDOFJointTrajectory),
            ('/human/predicted_motion/bounds/body_3', Float32MultiArray),
            ('/human/action/body_3', String),
            ('/human/action/scores/body_3', Float32MultiArray),
            ('/human/predicted_motion/markers/body_3', MarkerArray)]
        motion, bounds, label, scores, marker_array = (
            payload if not isinstance(payload, bytes) else deserialize_message(payload, msg_type)
            for _, msg_type, payload in messages)
        assert motion == trajectory_from_motion(p.future, p.stamp_ns, 'cam', p.joint_names,
                                                p.dt_s)
        paired = bounds_from_message(bounds)
        assert paired.stamp_ns == p.stamp_ns
        np.testing.assert_array_equal(paired.radii, p.bounds.astype(np.float32))
        assert label == label_message(p.label) and scores == scores_message(p.scores)
        assert marker_array == skeleton_markers(p.future, p.observed[-1], edges, p.stamp_ns,
                                                'cam', 3, SkeletonMarkerStyle(lifetime_s=0.25),
                                                p.bounds)

    def test_no_markers_when_switched_off(self, checkpoint, prediction):
        params = PredictorParameters(model_path=str(checkpoint), publish_markers=False)
        outputs = PredictionOutputs.from_parameters(params, get_layout('ntu-25').edges())
        assert [topic for topic, _, _ in outputs.messages(prediction)] == [
            '/human/predicted_motion/body_3', '/human/predicted_motion/bounds/body_3',
            '/human/action/body_3', '/human/action/scores/body_3']


class TestPredictionPublisher:
    """Per-body publishers on a real rclpy node, counted in its ROS graph."""

    @staticmethod
    def publisher_counts(node: rclpy.node.Node, topics: OutputTopics, body_id: int) -> list[int]:
        return [node.count_publishers(topic) for topic, _ in topics.of_body(body_id)]

    def test_publishers_of_a_body_the_core_forgot_are_destroyed(self, context, checkpoint):
        params = PredictorParameters(model_path=str(checkpoint))
        core = build_core(params)
        topics = OutputTopics.from_parameters(params)
        node = rclpy.create_node('prediction_publisher_test', context=context)
        try:
            publisher = PredictionPublisher(
                node, PredictionOutputs.from_parameters(params, core.runner.meta.edges),
                qos_profile(params.output_qos, params.qos_depth))
            outputs = len(topics.of_body(3))          # trajectory, bounds, label, scores, markers
            assert outputs == 5 and self.publisher_counts(node, topics, 3) == [0] * outputs
            waitables = len(list(node.waitables))
            for stamp in (PERIOD_NS * (k + 1) for k in range(TAU)):
                for body in (0, 3):
                    core.push(body, Frame(stamp, skeleton(25, stamp, body), 'cam'))
            for prediction in core.step_many([0, 3]):
                publisher.publish(prediction)
            publisher.retain(core.bodies())
            assert self.publisher_counts(node, topics, 3) == [1] * outputs
            # No event handlers: nothing the executor could be waiting on when destroyed.
            assert len(list(node.waitables)) == waitables
            later = stamp + int(core.config.forget_after_s * 1e9) + PERIOD_NS
            core.push(0, Frame(later, skeleton(25, later), 'cam'))  # body 3 is now forgotten
            assert core.bodies() == [0]
            publisher.retain(core.bodies())
            assert self.publisher_counts(node, topics, 3) == [0] * outputs
            publisher.retain([])  # body 0's publishers exist from start-up and stay
            assert self.publisher_counts(node, topics, 0) == [1] * outputs
        finally:
            node.destroy_node()


class TestCommandLine:
    def test_help_lists_every_parameter(self, capsys):
        with pytest.raises(SystemExit) as exit_info:
            predictor_main(['--help'])
        assert exit_info.value.code == 0
        text = capsys.readouterr().out
        assert all(f'  {spec.name} (default ' in text for spec in fields(PredictorParameters))

    def test_missing_params_file_is_a_usage_error(self, capsys):
        assert predictor_main(['--ros-args', '--params-file', '/no/such/params.yaml']) == 2
        assert 'invalid ROS arguments' in capsys.readouterr().err

    def test_unknown_option_is_a_usage_error(self):
        with pytest.raises(SystemExit) as exit_info:
            predictor_main(['--bogus'])
        assert exit_info.value.code == 2


def test_a_noted_stop_signal_ends_the_spin_while_the_context_is_still_up(monkeypatch):
    """rclpy's signal thread wakes the executors *before* it shuts the contexts down; an
    executor woken in between, the signal noted and the context still up, must stop
    (``executor.spin()`` waited again, for ever: managed_predictor hung so after SIGINT).

    That moment is made here: SIGINT to the main thread while it waits (Python's handler,
    clean_stop's, runs once the wait returns), then one wake of the executor, as by
    rclpy's guard condition, and no context shutdown; a watchdog shuts the context down
    after 10 s so that a regression fails instead of hanging.
    """
    context = Context()
    rclpy.init(context=context, domain_id=1 + (os.getpid() + 51) % 100)
    node = rclpy.create_node('stop_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    handlers = {signum: signal.getsignal(signum) for signum in clean_stop.STOP_SIGNALS}
    monkeypatch.setattr(clean_stop, '_received', [])
    spun = threading.Event()

    def signal_then_wake() -> None:
        time.sleep(0.3)  # the main thread is back in its wait
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
        executor.wake()
        if not spun.wait(10.0):
            context.shutdown()
            executor.wake()

    def start_in_the_spin() -> None:
        start.cancel()
        threading.Thread(target=signal_then_wake, daemon=True).start()

    start = node.create_timer(0.01, start_in_the_spin)
    clean_stop.note_signals()
    try:
        began = time.monotonic()
        spin_until_stopped(executor, node)
        spun.set()
        assert context.ok(), 'the spin ended only when the watchdog shut the context down'
        assert clean_stop.received() == 'SIGINT' and time.monotonic() - began < 5.0
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
