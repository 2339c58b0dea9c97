"""What the node tests share: the node as a process, a probe node, a pose player.

The tiny random-init checkpoint (``make_checkpoint``), the synthetic skeleton, the
predictor started as its console script (``NodeProcess``) or in this process
(``node_running_here``), the test's own ROS node that plays input and records every
output (``Probe``), and the topics and timings they agree on. The DDS context fixture
``ros_context`` is in ``test/integration/node/conftest.py``.
"""

import contextlib
import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest
import rclpy
import torch
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from model_helpers import BOUND_LEVELS, bound_table
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32MultiArray, String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

from msg_adapters.diagnostics import array_statuses
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.stamps import NS_PER_S, header_fields
from ngc_ros.data.layouts import get_layout
from ngc_ros.model.checkpoint import CheckpointMeta, save_checkpoint
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.ngc import NGCNet

PREDICTOR = Path(sys.executable).with_name('predictor')
MANAGED_PREDICTOR = Path(sys.executable).with_name('managed_predictor')
DOMAIN_ID = 1 + os.getpid() % 100
TAU, HORIZON, PERIOD_S = 5, 3, 0.04
PERIOD_NS = round(PERIOD_S * NS_PER_S)
CLASS_NAMES = ('walk', 'wave', 'sit')
SENSOR_FRAME = 'camera_link'
STATUS_NAME = 'human motion prediction'
TIMEOUT_S = 10.0
STARTUP_TIMEOUT_S = 60.0  # a node process's start-up on a loaded machine
DIAGNOSTICS_RATE_HZ = 5.0  # faster than the default 1 Hz, to keep the tests short

INPUT_TOPIC = '/human/skeleton'
DIAGNOSTICS_TOPIC = '/diagnostics'
RESULTS = {  # kind: (node parameter, default topic, message type)
    'motion': ('predicted_motion_topic', '/human/predicted_motion', MultiDOFJointTrajectory),
    'action': ('action_topic', '/human/action', String),
    'scores': ('action_scores_topic', '/human/action/scores', Float32MultiArray),
    'markers': ('markers_topic', '/human/predicted_motion/markers', MarkerArray),
}


def make_checkpoint(path: Path, layout_name: str, bounds: bool = False) -> Path:
    """Write a tiny random-init checkpoint (fast to run) for ``layout_name``; ``bounds``:
    with made-up calibrated bounds (the node then publishes them)."""
    layout = get_layout(layout_name)
    left, right = layout.lateral_pairs[0]
    config = NGCConfig(num_joints=layout.num_joints, tau=TAU, horizon=HORIZON,
                       num_classes=len(CLASS_NAMES), edges=layout.edges(), lstm_layers=1,
                       hidden_per_joint=2, tc_channels=4, decoder_hidden_per_joint=2,
                       semantic_channels=4, action_dims_per_joint=(2, 2))
    torch.manual_seed(0)
    calibrated = ({'bound_levels': BOUND_LEVELS, 'bound_radii': bound_table(config)} if bounds
                  else {})
    meta = CheckpointMeta(config=config, layout=layout_name, joint_names=layout.joint_names,
                          frame_period_s=PERIOD_S, class_names=CLASS_NAMES,
                          heading_joints=(layout.root, layout.index(left), layout.index(right)),
                          **calibrated)
    return save_checkpoint(path, NGCNet(config), meta)


def skeleton(joint_count: int, stamp_ns: int, body_id: int = 0) -> np.ndarray:
    """A smoothly moving synthetic skeleton (metres, about 1 m above the floor)."""
    rest = np.random.default_rng(body_id).normal(scale=0.3, size=(joint_count, 3))
    phase = np.arange(joint_count)[:, None] * 0.3 + np.arange(3)
    t = stamp_ns / NS_PER_S
    return rest + [body_id, 0.0, 1.0] + 0.05 * np.sin(2 * math.pi * 0.7 * t + phase)


class NodeProcess:
    """The predictor started like a user does: console script plus a parameter file.

    ``executable`` is another console script of the package (``managed_predictor``),
    ``namespace`` the node's (``/x``: it is then ``/x/predictor``).
    """

    def __init__(self, workdir: Path, parameters: dict, executable: Path = PREDICTOR,
                 namespace: str = '') -> None:
        if not executable.is_file():
            pytest.fail(f'{executable} missing: run `pip install -e . --no-deps`')
        params_file = workdir / 'predictor.yaml'
        params_file.write_text(yaml.safe_dump({f'{namespace}/predictor' if namespace else
                                                'predictor': {'ros__parameters': parameters}}))
        ros_args = ('-r', f'__ns:={namespace}') if namespace else ()
        self.log_path = workdir / 'predictor.log'
        env = {**os.environ, 'ROS_DOMAIN_ID': str(DOMAIN_ID),
               'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST', 'PYTHONUNBUFFERED': '1'}
        with self.log_path.open('w') as log:
            self.process = subprocess.Popen(
                [str(executable), '--ros-args', '--params-file', str(params_file), *ros_args],
                stdout=log, stderr=subprocess.STDOUT, env=env)

    def log(self) -> str:
        """Everything the node printed so far."""
        return self.log_path.read_text()

    def wait(self, timeout_s: float = 20.0) -> int:
        """Wait for the process to exit and return its exit code."""
        try:
            return self.process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            pytest.fail(f'predictor did not exit within {timeout_s} s:\n{self.log()}')

    def stop(self, signum: int = signal.SIGINT) -> int:
        """Send ``signum`` and return the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(signum)
        return self.wait()


class Probe:
    """The test's own ROS node: plays input and records every output message.

    A non-empty ``prefix`` moves every topic under it (pass
    :attr:`topic_parameters` to the node), so that nodes of different tests
    alive at the same time cannot be mistaken for one another.
    """

    count = 0  # probes made so far, for unique node names

    def __init__(self, context: Context, input_type: type, input_reliable: bool,
                 prefix: str = '', body_suffixes: tuple[str, ...] = ('',)) -> None:
        Probe.count += 1
        self.node = rclpy.create_node(f'ngc_test_probe_{Probe.count}', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        topics = {'input_topic': INPUT_TOPIC, 'diagnostics_topic': DIAGNOSTICS_TOPIC,
                  **{param: topic for param, topic, _ in RESULTS.values()}}
        self.topic_parameters = {param: prefix + topic for param, topic in topics.items()
                                 if prefix}
        reliability = ReliabilityPolicy.RELIABLE if input_reliable else \
            ReliabilityPolicy.BEST_EFFORT
        self.input = self.node.create_publisher(
            input_type, prefix + INPUT_TOPIC, QoSProfile(depth=100, reliability=reliability))
        self.published = 0
        self.messages: dict[str, list] = defaultdict(list)
        self.subscriptions = {
            'diagnostics': self._record(DiagnosticArray, prefix + DIAGNOSTICS_TOPIC, 'diagnostics')}
        for suffix in body_suffixes:
            for kind, (_, topic, msg_type) in RESULTS.items():
                self.subscriptions[kind + suffix] = self._record(
                    msg_type, prefix + topic + suffix, kind + suffix)

    def _record(self, msg_type: type, topic: str, key: str):
        return self.node.create_subscription(
            msg_type, topic, self.messages[key].append, QoSProfile(depth=1000))

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()

    def spin_until(self, condition: Callable[[], object], what: str,
                   timeout_s: float = TIMEOUT_S) -> None:
        """Process callbacks until ``condition()`` holds; fail naming ``what`` otherwise."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                pytest.fail(f'timed out after {timeout_s} s waiting for {what}')
            self.executor.spin_once(timeout_sec=0.02)

    def spin_for(self, seconds: float) -> None:
        """Process callbacks for ``seconds``."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.005)

    def connect(self, node: NodeProcess, outputs: tuple[str, ...],
                start_up_s: float = STARTUP_TIMEOUT_S) -> None:
        """Wait until the node's subscription and the given kinds of output are matched
        (its start-up may take ``start_up_s``)."""
        self.spin_until(lambda: self.input.get_subscription_count() >= 1 or
                        node.process.poll() is not None, 'the node to subscribe to the input',
                        start_up_s)
        assert node.process.poll() is None, node.log()
        for kind in outputs:
            subscription = self.subscriptions[kind]
            self.spin_until(lambda s=subscription: s.get_publisher_count() >= 1,
                            f'a publisher on {subscription.topic_name}')

    def publish(self, msg: object) -> None:
        self.input.publish(msg)
        self.published += 1

    def statuses(self) -> list[dict[str, str]]:
        """Values of every predictor status received so far, oldest first."""
        return [status.values for msg in self.messages['diagnostics']
                for status in array_statuses(msg)[1] if STATUS_NAME in status.name]

    def settled_diagnostics(self) -> dict[str, str]:
        """Values of the first status that accounts for every message published so far."""
        def settled() -> dict[str, str] | None:
            return next((s for s in reversed(self.statuses())
                         if int(s['messages_received']) == self.published), None)
        self.spin_until(settled, f'diagnostics counting {self.published} input messages')
        return settled()

    def trajectory_stamps(self, key: str = 'motion') -> list[int]:
        return [header_fields(m.header)[0] for m in self.messages[key]]


class PosePlayer:
    """Plays PoseArray frames of one body on a stamp clock the tests can bend."""

    def __init__(self, probe: Probe, joint_count: int) -> None:
        self.probe = probe
        self.joint_count = joint_count
        self.stamp_ns = 1_000 * NS_PER_S
        self.frame_id = SENSOR_FRAME

    def send(self, joints: np.ndarray, stamp_ns: int, frame_id: str | None = None) -> None:
        self.probe.publish(pose_array_from_joints(joints, stamp_ns, frame_id or self.frame_id))

    def good(self) -> int:
        """Publish the next good frame, one model period after the previous; return its stamp."""
        self.stamp_ns += PERIOD_NS
        self.send(skeleton(self.joint_count, self.stamp_ns), self.stamp_ns)
        return self.stamp_ns

    def restart(self) -> None:
        """Jump the clock past max_gap_s so the node's buffer starts afresh."""
        self.stamp_ns += 2 * NS_PER_S

    def play_until_output(self, frames: int) -> int:
        """Publish ``frames`` good frames and wait for the trajectory of the last one."""
        for _ in range(frames):
            stamp = self.good()
        self.probe.spin_until(lambda: stamp in self.probe.trajectory_stamps(),
                              f'the trajectory stamped {stamp}')
        return stamp


def pose_parameters(checkpoint: Path, **changes: object) -> dict:
    """Parameters of a PoseArray node on the tiny checkpoint.

    Input is reliable and deep enough to hold a burst of frames published
    back-to-back (far faster than any tracker), so that counts are exact.
    """
    return {'model_path': str(checkpoint), 'input_qos': 'reliable', 'qos_depth': 100,
            'diagnostics_rate_hz': DIAGNOSTICS_RATE_HZ, **changes}


@contextlib.contextmanager
def node_running_here(params_file: Path) -> Iterator[object]:
    """A PredictorNode started from ``params_file`` and spun in a thread of this process.

    In-process so that a test can reach into it (make the real model fail for a while) or
    start many cheaply; probes talk to it over DDS like to any node.
    """
    context = Context()
    rclpy.init(args=['--ros-args', '--params-file', str(params_file)], context=context,
               domain_id=DOMAIN_ID)
    from ngc_ros.node.predictor_node import PredictorNode
    node = PredictorNode(context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=spin_quietly, args=(executor,), daemon=True)
    thread.start()
    try:
        yield node
    finally:
        node.stop_callbacks()
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
        thread.join(5)


def spin_quietly(executor: SingleThreadedExecutor) -> None:
    """Spin until the context shuts down (which rclpy reports by raising)."""
    try:
        executor.spin()
    except ExternalShutdownException:
        pass
