"""The managed (lifecycle) predictor, driven through its real lifecycle services over DDS.

``managed_predictor`` runs as its own process, in a namespace of its own; this process
calls ``<ns>/predictor/change_state`` and ``get_state`` as ``ros2 lifecycle`` does (by
transition label), plays frames and watches the graph: which publishers and
subscriptions exist in each state, what is published.
"""

import os
import signal

import pytest
from geometry_msgs.msg import PoseArray
from lifecycle_msgs.srv import ChangeState, GetState
from node_helpers import (
    HORIZON,
    MANAGED_PREDICTOR,
    RESULTS,
    STARTUP_TIMEOUT_S,
    TAU,
    NodeProcess,
    PosePlayer,
    Probe,
    make_checkpoint,
    pose_parameters,
)
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter

from msg_adapters.trajectory import motion_from_trajectory
from ngc_ros.cli.managed_predictor import main as managed_predictor_main

NAMESPACE = '/managed_test'
NODE = f'{NAMESPACE}/predictor'
OUTPUTS = (*RESULTS, 'diagnostics')
ANSWER_TIMEOUT_S = 30.0


class Lifecycle:
    """A client of the managed node's lifecycle and parameter services, on the probe."""

    def __init__(self, probe: Probe, node: NodeProcess) -> None:
        self.probe, self.node = probe, node
        self._change = probe.node.create_client(ChangeState, f'{NODE}/change_state')
        self._get = probe.node.create_client(GetState, f'{NODE}/get_state')
        self._set = probe.node.create_client(SetParameters, f'{NODE}/set_parameters')

    def _call(self, client, request):
        """The answer of ``client``'s service to ``request``; the first call waits for the
        process to start (importing torch takes a while on a loaded machine)."""
        self.probe.spin_until(lambda: client.service_is_ready() or self.node.process.poll()
                              is not None, f'the service {client.srv_name}', STARTUP_TIMEOUT_S)
        assert self.node.process.poll() is None, self.node.log()
        future = client.call_async(request)
        self.probe.spin_until(future.done, f'the answer of {client.srv_name}', ANSWER_TIMEOUT_S)
        return future.result()

    def state(self) -> str:
        return self._call(self._get, GetState.Request()).current_state.label

    def transition(self, label: str) -> bool:
        """Ask for the transition called ``label``; whether it succeeded."""
        request = ChangeState.Request()
        request.transition.label = label
        return self._call(self._change, request).success

    def set(self, name: str, value: object):
        """Set one parameter; the SetParametersResult."""
        request = SetParameters.Request(parameters=[Parameter(name, value=value)
                                                    .to_parameter_msg()])
        return self._call(self._set, request).results[0]


def publisher_counts(probe: Probe) -> dict[str, int]:
    """Publishers the probe's output subscriptions see, per kind of output."""
    return {kind: probe.subscriptions[kind].get_publisher_count() for kind in OUTPUTS}


def wait_unplugged(probe: Probe) -> None:
    """Wait until the node has no publisher on any output and no input subscription."""
    probe.spin_until(lambda: probe.input.get_subscription_count() == 0 and
                     not any(publisher_counts(probe).values()),
                     'the node to leave the input and output topics')


@pytest.fixture
def managed(ros_context, tmp_path):
    """A managed predictor on its own checkpoint (a file the test may delete), unconfigured."""
    checkpoint = make_checkpoint(tmp_path / 'model.pt', 'ntu-25')
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix=NAMESPACE)
    node = NodeProcess(tmp_path, pose_parameters(checkpoint, **probe.topic_parameters),
                       MANAGED_PREDICTOR, NAMESPACE)
    try:
        yield Lifecycle(probe, node), PosePlayer(probe, 25), checkpoint
    finally:
        probe.close()
        exit_code = node.stop()
    assert exit_code == 0, node.log()
    assert 'Traceback' not in node.log(), node.log()


def test_each_transition_does_what_it_says(managed):
    lifecycle, player, checkpoint = managed
    probe = player.probe
    assert lifecycle.state() == 'unconfigured'
    # The services answered, so the node is discovered: nothing of the predictor is up.
    assert probe.input.get_subscription_count() == 0
    assert not any(publisher_counts(probe).values())

    assert lifecycle.transition('configure')
    assert lifecycle.state() == 'inactive'
    probe.spin_for(0.5)  # configured, not active: still nothing on the graph
    assert probe.input.get_subscription_count() == 0
    assert not any(publisher_counts(probe).values())
    assert lifecycle.node.log().count('configured: ntu-25 model') == 1

    assert lifecycle.transition('activate')
    assert lifecycle.state() == 'active'
    probe.connect(lifecycle.node, OUTPUTS)
    stamp = player.play_until_output(TAU)
    motion = motion_from_trajectory(probe.messages['motion'][-1])
    assert motion.stamp_ns == stamp and motion.future.shape == (HORIZON, 25, 3)
    probe.spin_until(lambda: probe.messages['diagnostics'], 'diagnostics while active')

    assert lifecycle.transition('deactivate')
    assert lifecycle.state() == 'inactive'
    wait_unplugged(probe)
    received = {kind: len(probe.messages[kind]) for kind in OUTPUTS}
    for _ in range(TAU + 2):
        player.good()
    probe.spin_for(1.0)
    assert {kind: len(probe.messages[kind]) for kind in OUTPUTS} == received

    # The model stays loaded while inactive: gone from disk, it still predicts.
    checkpoint.unlink()
    assert lifecycle.transition('activate')
    probe.connect(lifecycle.node, OUTPUTS)
    player.play_until_output(TAU)  # the buffer started afresh: a full window first
    assert lifecycle.node.log().count('configured: ntu-25 model') == 1

    assert lifecycle.transition('deactivate')
    assert lifecycle.transition('cleanup')
    assert lifecycle.state() == 'unconfigured'
    # Cleanup freed the model: configuring again must read the file, which is gone.
    assert not lifecycle.transition('configure')
    assert lifecycle.state() == 'unconfigured'
    assert 'configure failed: invalid parameters: model_path' in lifecycle.node.log()

    assert lifecycle.transition('shutdown')
    assert lifecycle.state() == 'finalized'
    wait_unplugged(probe)


def test_a_failed_configure_is_fixed_by_a_set_and_configured_parameters_are_read_only(
        managed):
    lifecycle, player, _ = managed
    assert lifecycle.set('tau', TAU + 2).successful       # unconfigured: taken, unchecked
    assert not lifecycle.transition('configure')           # the checkpoint's tau differs
    assert lifecycle.state() == 'unconfigured'
    failure = next(line for line in lifecycle.node.log().splitlines()
                   if 'configure failed' in line)
    assert 'cannot use' in failure and 'tau' in failure, failure
    refused = lifecycle.set('qos_depth', 0)                # out of range: never taken
    assert not refused.successful and 'qos_depth must be in [1, 10000]' in refused.reason
    assert lifecycle.set('tau', 0).successful
    assert lifecycle.transition('configure')
    assert lifecycle.state() == 'inactive'
    refused = lifecycle.set('tau', TAU)                    # configured: read, so refused
    assert not refused.successful and 'tau is read-only' in refused.reason
    assert 'read at configure' in refused.reason


def test_sigint_while_active_exits_0(managed):
    lifecycle, player, _ = managed
    assert lifecycle.transition('configure') and lifecycle.transition('activate')
    player.probe.connect(lifecycle.node, ('motion',))
    player.play_until_output(TAU)
    assert lifecycle.node.stop(signal.SIGINT) == 0, lifecycle.node.log()


def test_the_plain_node_has_no_lifecycle(ros_context, tmp_path):
    """``predictor`` is unchanged: it predicts from start-up and offers no lifecycle service."""
    checkpoint = make_checkpoint(tmp_path / 'model.pt', 'ntu-25')
    namespace = f'/plain_test_{os.getpid()}'
    probe = Probe(ros_context, PoseArray, input_reliable=True, prefix=namespace)
    node = NodeProcess(tmp_path, pose_parameters(checkpoint, **probe.topic_parameters),
                       namespace=namespace)
    try:
        probe.connect(node, ('motion',), STARTUP_TIMEOUT_S)
        player = PosePlayer(probe, 25)
        player.play_until_output(TAU)

        def services() -> list[str]:
            names = probe.node.get_service_names_and_types_by_node('predictor', namespace)
            return [name for name, _ in names]
        probe.spin_until(lambda: f'{namespace}/predictor/get_parameters' in services(),
                         "the plain node's parameter services")
        assert not [name for name in services() if 'state' in name or 'transition' in name]
    finally:
        probe.close()
        assert node.stop() == 0, node.log()


def test_the_command_line_is_the_predictors(capsys):
    with pytest.raises(SystemExit) as exit_info:
        managed_predictor_main(['--help'])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert text.startswith('usage: managed_predictor') and '  topic_preset (default ' in text
    assert managed_predictor_main(['--ros-args', '--params-file', '/no/such/params.yaml']) == 2
    assert 'managed_predictor: invalid ROS arguments' in capsys.readouterr().err
