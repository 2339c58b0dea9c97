"""The predictor node: skeleton frames in, predicted motion and action out.

Threading: the input subscription only decodes each message and hands it to a
:class:`FrameInbox`, so it never waits for the model. A :class:`TickWorker`
thread runs, one at a time, the inference tick and the diagnostics, so the
core is only ever touched from one thread; it is woken by each frame
(``tick_mode: every_frame``) or by a timer on the node clock (``tick_mode:
timer``; /clock under use_sim_time). A tick is one :class:`PredictionPipeline`
step over everything the inbox collected (latest frame wins). The executor
only runs cheap callbacks, so spin the node with a SingleThreadedExecutor: a
MultiThreadedExecutor's pool beside the worker stalled ticks for 1-3 s on 2
cores (measured with the demo bag).

Warnings are throttled per reason (:class:`WarningThrottle`), so a flood of one kind
of bad input cannot hide another; the diagnostics count every one. After each tick
the publishers of bodies the core has forgotten are destroyed.

A tick or a report that raises does not stop the worker: the exception is counted,
logged (:class:`InternalErrorLog`) and the bodies of the failed tick are forgotten;
the next frames tick again and /diagnostics keeps coming, at ERROR while ticks fail.
"""

import time
from collections.abc import Iterable

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.node import Node

from msg_adapters.cdr import CdrFormatError
from msg_adapters.diagnostics import diagnostic_array
from ngc_ros.model.threads import limit_blas_threads
from ngc_ros.node.callback_gate import CallbackGate
from ngc_ros.node.core_setup import build_core
from ngc_ros.node.diagnostics_report import DiagnosticsReporter
from ngc_ros.node.frame_inbox import FrameInbox
from ngc_ros.node.input_decoding import DecodedInput, input_decoder
from ngc_ros.node.internal_errors import InternalErrorLog
from ngc_ros.node.parameters import declare_parameters
from ngc_ros.node.prediction_outputs import PredictionOutputs
from ngc_ros.node.prediction_pipeline import PredictionPipeline
from ngc_ros.node.prediction_publisher import PredictionPublisher
from ngc_ros.node.qos import qos_profile
from ngc_ros.node.tick_worker import TickWorker
from ngc_ros.node.warning_throttle import WarningThrottle

NODE_NAME = 'predictor'
WARNING_THROTTLE_S = 2.0
DIAGNOSTICS_DEPTH = 10


class PredictorNode(Node):
    """ROS shell around one PredictionPipeline; raises StartupError for a bad configuration."""

    def __init__(self, context: Context | None = None) -> None:
        """Start up in ``context`` (default: rclpy's global one), parameters from its args."""
        super().__init__(NODE_NAME, context=context)
        params = declare_parameters(self)
        limit_blas_threads(params.torch_threads)  # the node owns its process
        core = build_core(params)
        meta = core.runner.meta
        self._throttle = WarningThrottle(WARNING_THROTTLE_S)
        self._errors = InternalErrorLog(self._throttle, self.get_logger().error)
        #: Bodies of the tick in progress: the ones to forget should it fail.
        self._tick_bodies: set[int] = set()
        self._pipeline = PredictionPipeline(core, self._log_warning)
        self._decoder = input_decoder(params.input_type, core.input_joints)
        self._inbox = FrameInbox()
        self._publisher = PredictionPublisher(
            self, PredictionOutputs.from_parameters(params, meta.edges),
            qos_profile(params.output_qos, params.qos_depth))
        self._diagnostics_pub = self.create_publisher(
            DiagnosticArray, params.diagnostics_topic, DIAGNOSTICS_DEPTH)
        self._reporter = DiagnosticsReporter(
            f'{self.get_fully_qualified_name()}: human motion prediction', params.input_topic,
            time.monotonic())

        self._gate = CallbackGate()
        tick = self._gate.wrap(self._tick)
        diagnostics = self._gate.wrap(self._publish_diagnostics)
        # Diagnostics are wall-clock quantities: the worker reports on the steady clock.
        self._worker = TickWorker(tick, diagnostics, 1.0 / params.diagnostics_rate_hz,
                                  self._on_internal_error)
        self._wake_per_frame = params.tick_mode == 'every_frame'
        if not self._wake_per_frame:
            self.create_timer(1.0 / params.tick_rate_hz, self._gate.wrap(self._worker.wake))
        # A decoder that reads the serialised bytes gets them raw: no message object.
        self._raw_input = self._decoder.decode_cdr is not None
        self.create_subscription(
            self._decoder.msg_type, params.input_topic, self._gate.wrap(self._on_input),
            qos_profile(params.input_qos, params.qos_depth), raw=self._raw_input)
        self._worker.start()
        made = core.synthesised_joints
        self.get_logger().info(
            f'{meta.layout} model, tau {meta.tau}, horizon {meta.horizon}, '
            f'{len(meta.class_names)} classes; {params.input_type} input on '
            f'{params.input_topic} ({params.input_layout or meta.layout}, up {params.up_axis}, '
            f'{params.handedness}-handed'
            f'{"; synthesised: " + ", ".join(made) if made else ""}), tick {params.tick_mode}')

    def stop_callbacks(self, timeout_s: float = 5.0) -> bool:
        """Skip new callbacks and wait for running ones (call before destroy_node)."""
        closed = self._gate.close(timeout_s)
        return self._worker.stop(timeout_s) and closed

    def _on_input(self, msg: object) -> None:
        """Decode one input message and wake the worker: cheap, never blocks on the model.

        Raw bytes that are not the message (DDS does not check them) go to the pipeline
        as an undecodable input, to be counted and warned about there.
        """
        try:
            decoded = (self._decoder.decode_cdr(msg) if self._raw_input
                       else self._decoder.decode(msg))
        except CdrFormatError as err:
            decoded = DecodedInput([], undecodable=str(err))
        self._inbox.put(decoded)
        if self._wake_per_frame:
            self._worker.wake()

    def _tick(self) -> None:
        """Run the pipeline on everything received since the last tick; publish the results.

        Then drop the publishers of bodies the core forgot, so that trackers handing out
        a new id per person do not leave the node with ever more topics.
        """
        inputs = self._inbox.drain()
        self._tick_bodies = _bodies_of(inputs)
        for prediction in self._pipeline.tick(inputs):
            self._publisher.publish(prediction)
        self._tick_bodies = set()
        self._publisher.retain(self._pipeline.core.bodies())

    def _on_internal_error(self, error: Exception) -> None:
        """A tick or report raised: count it, forget the tick's bodies, log it (throttled)."""
        bodies, self._tick_bodies = self._tick_bodies, set()
        self._pipeline.counters.internal_errors += 1
        for body_id in bodies:
            self._pipeline.core.forget(body_id)
        self._errors.report(error, bodies, time.monotonic())

    def _publish_diagnostics(self) -> None:
        status = self._reporter.report(time.monotonic(), self._inbox.messages_received,
                                       self._pipeline.core, self._pipeline.latency,
                                       self._pipeline.counters)
        self._diagnostics_pub.publish(
            diagnostic_array([status], self.get_clock().now().nanoseconds))

    def _log_warning(self, reason: str, text: str) -> None:
        """Log a pipeline warning, throttled per reason (the diagnostics count them all)."""
        admitted = self._throttle.admit(reason, text, time.monotonic())
        if admitted is not None:
            self.get_logger().warning(admitted)


def _bodies_of(inputs: Iterable[DecodedInput]) -> set[int]:
    """Ids of the bodies that have a frame in ``inputs``."""
    return {body_id for decoded in inputs for body_id, _ in decoded.frames}
