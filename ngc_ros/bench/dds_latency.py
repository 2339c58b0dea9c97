"""End-to-end latency over DDS: publisher -> the real predictor process -> subscriber.

The node is started as a user starts it (``predictor --ros-args --params-file FILE``).
This process publishes PoseArray frames at a fixed rate, each stamped with the wall
clock just before it is sent, and receives the predicted trajectories; the node copies
the stamp of the newest input frame it used into the output header, so receive time
minus header stamp is the whole path: serialisation, DDS both ways, the node's queue,
its inference and publication. The trajectory is taken raw and only its header stamp
read (a Python subscriber building the message object adds milliseconds of its own,
docs/benchmark.md). DDS is
confined to this machine and one domain id.
"""
from __future__ import annotations

import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from msg_adapters.cdr import CdrReader
from msg_adapters.diagnostics import array_statuses
from msg_adapters.skeleton import pose_array_from_joints
from msg_adapters.topics import qos_profile
from ngc_ros.bags.live import NodeProcess
from ngc_ros.bench.proc_stats import ProcessSample, cpu_percent, sample_process
from ngc_ros.bench.shapes import skeleton_motion
from ngc_ros.model.checkpoint import read_checkpoint
from ngc_ros.pipeline.contract import DIAGNOSTICS_TOPIC, PREDICTED_MOTION_TOPIC, SKELETON_TOPIC
from ngc_ros.pipeline.diagnostics import Percentiles, percentiles

INPUT_TOPIC = SKELETON_TOPIC
OUTPUT_TOPIC = PREDICTED_MOTION_TOPIC
FRAME_ID = 'camera'
START_TIMEOUT_S = 60.0
WARMUP_S = 3.0
#: Length of the windows at the start and end of a run over which CPU % is averaged.
CPU_WINDOW_S = 5.0


@dataclass(frozen=True)
class DdsResult:
    """One input rate: latency, throughput and the node's resources at start and end."""

    rate_hz: float
    duration_s: float
    sent: int
    received: int
    latency: Percentiles
    cpu_start_pct: float
    cpu_end_pct: float
    rss_start_mb: float
    rss_end_mb: float
    #: The node's own tick latency (p50, p99 ms) over its last ticks, from its
    #: /diagnostics at the end of the run (None if no report came): what DDS adds is
    #: the end-to-end figure less this.
    node_tick_ms: tuple[float, float] | None = None


@contextmanager
def predictor_process(model: Path, workdir: Path, domain_id: int) -> Iterator[NodeProcess]:
    """The predictor node on ``model`` with otherwise default parameters; stopped on exit."""
    params = workdir / 'bench_predictor.yaml'
    params.write_text(yaml.safe_dump({'predictor': {'ros__parameters': {
        'model_path': str(model)}}}))
    env = {'ROS_DOMAIN_ID': str(domain_id), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    with NodeProcess(params, {}, workdir / 'bench_predictor.log', env) as node:
        yield node


class _Client:
    """This process's ROS side: the skeleton publisher and the trajectory subscriber."""

    def __init__(self, context: Context) -> None:
        self.node = Node('ngc_bench_client', context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.publisher = self.node.create_publisher(
            PoseArray, INPUT_TOPIC, qos_profile('sensor_data', 10))
        self.latencies_s: list[float] = []
        # Raw: the stamp is read from the bytes, so the latency is the node's and the
        # transport's, not this process's building of 250 Transform objects.
        self.node.create_subscription(MultiDOFJointTrajectory, OUTPUT_TOPIC, self._on_output,
                                      qos_profile('reliable', 100), raw=True)
        #: The values of the node's latest diagnostics report.
        self.diagnostics: dict[str, str] = {}
        self.node.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, self._on_diagnostics,
                                      10)

    def _on_output(self, data: bytes) -> None:
        now_ns = time.time_ns()
        self.latencies_s.append((now_ns - CdrReader(data).stamp_ns()) / 1e9)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        for status in array_statuses(msg)[1]:
            self.diagnostics = status.values

    def node_tick_ms(self) -> tuple[float, float] | None:
        """(p50, p99) of the node's tick latency in its latest report, if it had any."""
        try:
            return (float(self.diagnostics['inference_latency_p50_ms']),
                    float(self.diagnostics['inference_latency_p99_ms']))
        except (KeyError, ValueError):  # no report yet, or 'n/a' before the first tick
            return None

    def connected(self) -> bool:
        """Whether the node subscribes to the input and publishes the output."""
        return (self.publisher.get_subscription_count() >= 1
                and self.node.count_publishers(OUTPUT_TOPIC) >= 1)

    def spin_until(self, deadline: float) -> None:
        """Handle arriving outputs until the monotonic clock reaches ``deadline``."""
        while (remaining := deadline - time.monotonic()) > 0:
            self.executor.spin_once(timeout_sec=remaining)

    def play(self, motion: np.ndarray, rate_hz: float, seconds: float) -> int:
        """Publish frames of ``motion`` (looped) at ``rate_hz`` for ``seconds``; the count."""
        period = 1.0 / rate_hz
        start = time.monotonic()
        count = int(seconds * rate_hz)
        for i in range(count):
            joints = motion[i % len(motion)]
            self.publisher.publish(pose_array_from_joints(joints, time.time_ns(), FRAME_ID))
            self.spin_until(start + (i + 1) * period)
        return count

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def _run_rate(client: _Client, pid: int, motion: np.ndarray, rate_hz: float,
              seconds: float) -> DdsResult:
    """Warm up, then play ``seconds`` of input sampling the node's CPU and RSS."""
    client.play(motion, rate_hz, WARMUP_S)
    client.spin_until(time.monotonic() + 0.5)
    client.latencies_s.clear()
    window = min(CPU_WINDOW_S, seconds / 4)
    samples: list[ProcessSample] = [sample_process(pid)]
    sent = client.play(motion, rate_hz, window)
    samples.append(sample_process(pid))
    sent += client.play(motion, rate_hz, seconds - 2 * window)
    samples.append(sample_process(pid))
    sent += client.play(motion, rate_hz, window)
    samples.append(sample_process(pid))
    client.diagnostics.clear()
    client.spin_until(time.monotonic() + 1.5)  # the next 1 Hz report, with the last ticks
    if not client.latencies_s:
        raise RuntimeError(f'no prediction came back at {rate_hz:g} Hz')
    return DdsResult(rate_hz, seconds, sent, len(client.latencies_s),
                     percentiles(client.latencies_s), cpu_percent(samples[0], samples[1]),
                     cpu_percent(samples[2], samples[3]), samples[0].rss_mb, samples[3].rss_mb,
                     client.node_tick_ms())


def measure_dds(model: Path, workdir: Path, rates_hz: list[float], seconds: float,
                domain_id: int) -> list[DdsResult]:
    """Latency at each input rate, all against one node process started on ``model``."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    joints = read_checkpoint(model)[1].config.num_joints
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    client = _Client(context)
    try:
        with predictor_process(model, workdir, domain_id) as node:
            deadline = time.monotonic() + START_TIMEOUT_S
            while not client.connected():
                if not node.alive() or time.monotonic() > deadline:
                    raise RuntimeError(f'the predictor did not come up:\n{node.log_tail(100)}')
                client.spin_until(time.monotonic() + 0.1)
            return [_run_rate(client, node.pid, skeleton_motion(joints, rate), rate, seconds)
                    for rate in rates_hz]
    finally:
        client.close()
        rclpy.shutdown(context=context)
