"""What a predicting node holds: subscription, tick worker, publishers, diagnostics.

:class:`ActivePredictor` is the ROS shell around one
:class:`~ngc_ros.pipeline.tick.PredictionPipeline` on a node: it subscribes to the
input, runs the pipeline's ``tick`` on the worker thread (:mod:`ngc_ros.node.worker`:
inbox, worker, gate and what a failed tick does) and publishes the predictions and
/diagnostics. The plain node makes one at start-up and keeps it; the managed node makes
one at each activate and destroys it at deactivate, keeping the core (the loaded model)
it was given. Everything between decoded input and output messages is the pipeline's,
shared with offline replay.

Warnings are throttled per reason (:class:`ThrottledWarnings`), so a flood of one kind
of bad input cannot hide another; the diagnostics count every one. After each tick
the publishers of bodies the core has forgotten are destroyed.

The parameters settable at runtime (:mod:`ngc_ros.node.parameters`) take effect as
follows (:meth:`ActivePredictor.on_parameters`): the body cap per message at the next
input message (both on the executor thread), the diagnostics rate at once (the worker's
wait is cut short), the outputs' markers and the label's settings at the next tick, on
the worker thread, which alone touches the core and publishes predictions. A failure
after the context has shut down (a signal while a tick publishes) is the end of the
process, not an internal error.
"""

import threading
import time
from collections.abc import Iterable

from rclpy.node import Node

from msg_adapters.cdr import CdrFormatError
from msg_adapters.diagnostics import diagnostic_array
from msg_adapters.topics import DiagnosticArray, qos_profile
from ngc_ros.core.predictor_core import PredictorCore
from ngc_ros.node.prediction_publisher import PredictionPublisher
from ngc_ros.node.worker import CallbackGate, FrameInbox, InternalErrorLog, TickWorker
from ngc_ros.pipeline.diagnostics import DiagnosticsReporter
from ngc_ros.pipeline.inputs import DecodedInput, InputDecoder, input_decoder
from ngc_ros.pipeline.outputs import PredictionOutputs
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.pipeline.throttled_log import ThrottledWarnings
from ngc_ros.pipeline.tick import PredictionPipeline

DIAGNOSTICS_DEPTH = 10


class ActivePredictor:
    """Subscribes, ticks the pipeline on ``core`` and publishes, on ``node``, from creation
    until :meth:`stop_callbacks` (and :meth:`destroy`, to take its entities off the node)."""

    def __init__(self, node: Node, params: PredictorParameters, core: PredictorCore) -> None:
        self._node = node
        warnings = ThrottledWarnings(node.get_logger().warning, time.monotonic)
        self._errors = InternalErrorLog(warnings.throttle, node.get_logger().error)
        #: Bodies of the tick in progress: the ones to forget should it fail.
        self._tick_bodies: set[int] = set()
        self._pipeline = PredictionPipeline(core, warnings)
        self._edges = core.runner.meta.edges
        self._decoder = self._input_decoder(params)
        # A tick can use at most a buffer's worth of frames of a body: keep no more.
        self._inbox = FrameInbox(core.buffer_capacity)
        #: Parameters set at runtime, for the worker to apply before its next tick.
        self._retuned: PredictorParameters | None = None
        self._retuned_lock = threading.Lock()
        self._publisher = PredictionPublisher(
            node, PredictionOutputs.from_parameters(params, self._edges),
            qos_profile(params.output_qos, params.qos_depth))
        self._diagnostics_pub = node.create_publisher(
            DiagnosticArray, params.diagnostics_topic, DIAGNOSTICS_DEPTH)
        self._reporter = DiagnosticsReporter(
            f'{node.get_fully_qualified_name()}: human motion prediction', params.input_topic,
            time.monotonic())

        self._gate = CallbackGate()
        tick = self._gate.wrap(self._tick)
        diagnostics = self._gate.wrap(self._publish_diagnostics)
        # Diagnostics are wall-clock quantities: the worker reports on the steady clock.
        self._worker = TickWorker(tick, diagnostics, 1.0 / params.diagnostics_rate_hz,
                                  self._on_internal_error)
        self._wake_per_frame = params.tick_mode == 'every_frame'
        self._timer = None if self._wake_per_frame else node.create_timer(
            1.0 / params.tick_rate_hz, self._gate.wrap(self._worker.wake))
        # Raw: the decoder reads the serialised bytes, no message object is built.
        self._subscription = node.create_subscription(
            self._decoder.msg_type, params.input_topic, self._gate.wrap(self._on_input),
            qos_profile(params.input_qos, params.qos_depth), raw=True)
        self._worker.start()

    def stop_callbacks(self, timeout_s: float = 5.0) -> bool:
        """Skip new callbacks and wait for running ones (call before destroying anything)."""
        closed = self._gate.close(timeout_s)
        return self._worker.stop(timeout_s) and closed

    def destroy(self) -> None:
        """Take the subscription, timer and publishers off the node (after stop_callbacks)."""
        self._node.destroy_subscription(self._subscription)
        if self._timer is not None:
            self._node.destroy_timer(self._timer)
        self._publisher.destroy()
        self._node.destroy_publisher(self._diagnostics_pub)

    def on_parameters(self, params: PredictorParameters) -> None:
        """Runtime-settable parameters were set (executor thread): apply them (module doc)."""
        self._decoder = self._input_decoder(params)
        self._worker.set_period(1.0 / params.diagnostics_rate_hz)
        with self._retuned_lock:
            self._retuned = params

    def _input_decoder(self, params: PredictorParameters) -> InputDecoder:
        """The decoder of the configured input, with the body cap per message."""
        return input_decoder(params.input_type, self._pipeline.core.input_joints,
                             params.max_bodies_per_message)

    def _on_input(self, data: bytes) -> None:
        """Decode one input message and wake the worker: cheap, never blocks on the model.

        Raw bytes that are not the message (DDS does not check them) go to the pipeline
        as an undecodable input, to be counted and warned about there. The time it took
        is the input handling time /diagnostics reports.
        """
        started = time.perf_counter()
        try:
            decoded = self._decoder.decode_cdr(data)
        except CdrFormatError as err:
            decoded = DecodedInput([], undecodable=str(err))
        self._inbox.put(decoded, time.perf_counter() - started)
        if self._wake_per_frame:
            self._worker.wake()

    def _tick(self) -> None:
        """Run the pipeline on everything received since the last tick; publish the results.

        Parameters set since the previous tick are applied first. Then drop the publishers
        of bodies the core forgot, so that trackers handing out a new id per person do not
        leave the node with ever more topics.
        """
        with self._retuned_lock:
            retuned, self._retuned = self._retuned, None
        if retuned is not None:
            self._publisher.reconfigure(PredictionOutputs.from_parameters(retuned, self._edges))
            self._pipeline.retune(retuned)
        inputs = self._inbox.drain()
        self._tick_bodies = _bodies_of(inputs)
        for prediction in self._pipeline.tick(inputs):
            self._publisher.publish(prediction)
        self._tick_bodies = set()
        self._publisher.retain(self._pipeline.core.bodies())

    def _on_internal_error(self, error: Exception) -> None:
        """A tick or report raised: count it, forget the tick's bodies, log it (throttled).

        Not when the context has shut down (SIGINT or SIGTERM arrived while a tick was
        publishing): rclpy then refuses every publish, and the process is ending anyway.
        """
        if not self._node.context.ok():
            return
        bodies, self._tick_bodies = self._tick_bodies, set()
        self._pipeline.counters.internal_errors += 1
        for body_id in bodies:
            self._pipeline.core.forget(body_id)
        self._errors.report(error, bodies, time.monotonic())

    def _publish_diagnostics(self) -> None:
        status = self._reporter.report(time.monotonic(), self._inbox.messages_received,
                                       self._pipeline.state(), self._pipeline.latency,
                                       self._inbox.stats())
        self._diagnostics_pub.publish(
            diagnostic_array([status], self._node.get_clock().now().nanoseconds))


def _bodies_of(inputs: Iterable[DecodedInput]) -> set[int]:
    """Ids of the bodies that have a frame in ``inputs``."""
    return {body_id for decoded in inputs for body_id, _ in decoded.frames}
