"""The predictor node: skeleton frames in, predicted motion and action out.

Threading: the input subscription (its own callback group) only decodes each
message and hands it to a :class:`FrameInbox`, so it never waits for the model.
The worker callback group runs, one at a time, the inference step (woken by a
guard condition on every frame, or by a timer in ``tick_mode: timer``) and the
1 Hz diagnostics, so the core is only ever touched from one thread. Each step
pushes all waiting frames into the core, then infers once per body that got an
accepted frame (latest frame wins; the frames in between are counted as
skipped). Spin it with a MultiThreadedExecutor.
"""

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from msg_adapters.diagnostics import diagnostic_array
from msg_adapters.markers import SkeletonMarkerStyle
from ngc_ros.core.predictor_core import Prediction
from ngc_ros.node.core_setup import build_core
from ngc_ros.node.diagnostics_report import DiagnosticsReporter, NodeCounters
from ngc_ros.node.frame_inbox import FrameInbox
from ngc_ros.node.input_decoding import input_decoder
from ngc_ros.node.latency import LatencyWindow
from ngc_ros.node.parameters import declare_parameters
from ngc_ros.node.prediction_publisher import OutputTopics, PredictionPublisher
from ngc_ros.node.qos import qos_profile

NODE_NAME = 'predictor'
DIAGNOSTICS_PERIOD_S = 1.0
WARNING_THROTTLE_S = 2.0
DIAGNOSTICS_DEPTH = 10


class PredictorNode(Node):
    """ROS shell around one PredictorCore; raises StartupError for a bad configuration."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME)
        params = declare_parameters(self)
        self._core = build_core(params)
        meta = self._core.runner.meta
        self._decoder = input_decoder(params.input_type, self._core.input_joints)
        self._inbox = FrameInbox()
        self._counters = NodeCounters()
        self._latency = LatencyWindow()
        self._publisher = PredictionPublisher(
            self,
            OutputTopics(params.predicted_motion_topic, params.action_topic,
                         params.action_scores_topic,
                         params.markers_topic if params.publish_markers else None),
            qos_profile(params.output_qos, params.qos_depth), meta.edges,
            SkeletonMarkerStyle(lifetime_s=params.marker_lifetime_s))
        self._diagnostics_pub = self.create_publisher(
            DiagnosticArray, params.diagnostics_topic, DIAGNOSTICS_DEPTH)
        self._reporter = DiagnosticsReporter(
            f'{self.get_fully_qualified_name()}: human motion prediction', params.input_topic,
            time.monotonic())

        worker = MutuallyExclusiveCallbackGroup()
        if params.tick_mode == 'every_frame':
            self._wake = self.create_guard_condition(self._step, worker)
        else:  # 'timer' follows the node clock, i.e. /clock under use_sim_time
            self._wake = None
            self.create_timer(1.0 / params.tick_rate_hz, self._step, worker)
        # Rates and latencies are wall-clock quantities: report on the steady clock.
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics, worker,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_subscription(
            self._decoder.msg_type, params.input_topic, self._on_input,
            qos_profile(params.input_qos, params.qos_depth),
            callback_group=MutuallyExclusiveCallbackGroup())
        self.get_logger().info(
            f'{meta.layout} model, tau {meta.tau}, horizon {meta.horizon}, '
            f'{len(meta.class_names)} classes; {params.input_type} input on '
            f'{params.input_topic}, tick {params.tick_mode}')

    def _on_input(self, msg: object) -> None:
        """Decode one input message and wake the worker: cheap, never blocks on the model."""
        self._inbox.put(self._decoder.decode(msg))
        if self._wake is not None:
            self._wake.trigger()

    def _step(self) -> None:
        """Feed every waiting frame to the core, infer per updated body, publish."""
        new_frames: dict[int, int] = {}
        for decoded in self._inbox.drain():
            for issue in decoded.issues:
                self._counters.body_issues[issue.reason] += 1
                self._warn(f'body-tracking input left out {issue.describe()}')
            for body_id, frame in decoded.frames:
                verdict = self._core.push(body_id, frame)
                if not verdict.accepted:
                    self._warn(f'rejected a frame of body {body_id}: {verdict.reason}')
                    continue
                if verdict.reset:
                    self._warn(f'reset the buffer of body {body_id}: {verdict.reason}')
                new_frames[body_id] = new_frames.get(body_id, 0) + 1
        if not new_frames:
            return
        bodies = sorted(new_frames)
        start = time.perf_counter()
        predictions = self._core.step_many(bodies)
        if any(p is not None for p in predictions):
            self._latency.add(time.perf_counter() - start)
        for body_id, prediction in zip(bodies, predictions, strict=True):
            if prediction is None:  # the buffer is still filling
                continue
            self._counters.skipped_frames += new_frames[body_id] - 1
            if _is_finite(prediction):
                self._publisher.publish(prediction)
            else:
                self._counters.non_finite_outputs += 1
                self._warn(f'withheld a non-finite prediction of body {body_id}')

    def _publish_diagnostics(self) -> None:
        status = self._reporter.report(time.monotonic(), self._inbox.messages_received,
                                       self._core, self._latency, self._counters)
        self._diagnostics_pub.publish(
            diagnostic_array([status], self.get_clock().now().nanoseconds))

    def _warn(self, text: str) -> None:
        """Count a warning and log it, throttled (the counters hold the full story)."""
        self._counters.warnings += 1
        self.get_logger().warning(text, throttle_duration_sec=WARNING_THROTTLE_S)


def _is_finite(prediction: Prediction) -> bool:
    """Whether every published number of a prediction is finite."""
    return bool(np.isfinite(prediction.future).all() and np.isfinite(prediction.scores).all())
