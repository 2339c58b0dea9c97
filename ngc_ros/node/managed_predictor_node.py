"""The predictor as a managed (lifecycle) node, driven through ``/predictor/change_state``.

The same shell as the plain node (:mod:`ngc_ros.node.predictor_node`), spread over the
ROS 2 lifecycle so that a launch system or a supervisor decides when the model is
loaded and when the node predicts:

=============  =========================================================================
transition     what the node does
=============  =========================================================================
(start-up)     declares the parameters (as the plain node; a set of a value the schema
               accepts is taken while unconfigured, of a dynamic one while configured),
               loads nothing: ``unconfigured``
configure      reads and validates the parameters, loads and checks the checkpoint
               (what makes the plain node exit 1 fails the transition instead, logged
               with the same line, and the node stays ``unconfigured``)
activate       subscribes, starts the tick worker, creates the publishers and
               /diagnostics: it predicts as the plain node does
deactivate     stops and takes off the graph the subscription, worker and publishers;
               the loaded model stays, and every body's buffer is forgotten, so the next
               activate starts afresh
cleanup        frees the model: back to ``unconfigured``, parameters settable again
shutdown       from any state: stops what runs, frees the model (``finalized``)
error          a transition that raised: frees everything, back to ``unconfigured``
=============  =========================================================================
"""

from rclpy.context import Context
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from ngc_ros.core.predictor_core import PredictorCore
from ngc_ros.node.active_predictor import ActivePredictor
from ngc_ros.node.parameters import declare_all, read_parameters
from ngc_ros.node.predictor_node import configuration_summary, configured_core
from ngc_ros.pipeline.contract import NODE_NAME
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError

SUCCESS = TransitionCallbackReturn.SUCCESS
#: What a read-only parameter needs while the node is configured.
_READ_AT_CONFIGURE = ('it is read at configure: deactivate and clean up the node, set it, '
                      'then configure again')


class ManagedPredictorNode(LifecycleNode):
    """The predictor node in lifecycle transitions; raises StartupError only for a
    parameter value of the wrong type (rclpy cannot even declare it)."""

    def __init__(self, context: Context | None = None) -> None:
        """Start ``unconfigured`` in ``context`` (default: rclpy's global one)."""
        super().__init__(NODE_NAME, context=context)
        self._configured: tuple[PredictorParameters, PredictorCore] | None = None
        self._active: ActivePredictor | None = None
        declare_all(self, self._on_parameters,
                    lambda: None if self._configured is None else _READ_AT_CONFIGURE)

    def _on_parameters(self, params: PredictorParameters) -> None:
        """A set was taken: while configured only a dynamic one (the schema refused the
        rest), applied as the plain node applies it; unconfigured, read at configure."""
        if self._configured is not None:
            self._configured = params, self._configured[1]
        if self._active is not None:
            self._active.on_parameters(params)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Read the parameters and load the model; FAILURE (logged) if they do not fit."""
        try:
            params = read_parameters(self, self.get_logger().warning)
            core = configured_core(params)
        except StartupError as error:
            self.get_logger().error(f'configure failed: {error}')
            return TransitionCallbackReturn.FAILURE
        self._configured = params, core
        self.get_logger().info(f'configured: {configuration_summary(params, core)}')
        return SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Subscribe and start predicting with the configured model."""
        self._active = ActivePredictor(self, *self._configured)
        return SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop predicting and publishing; keep the model, forget the bodies' buffers."""
        self._deactivate()
        core = self._configured[1]
        for body_id in core.bodies():
            core.forget(body_id)
        return SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Free the model and the parameters read; they may be set again."""
        self._configured = None
        return SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """From any state: stop what runs and free the model."""
        self._release()
        return SUCCESS

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """A transition raised: free everything and go back to ``unconfigured``."""
        self.get_logger().error(f'a transition from {state.label} failed: back to unconfigured')
        self._release()
        return SUCCESS

    def stop_callbacks(self, timeout_s: float = 5.0) -> bool:
        """Skip new callbacks and wait for running ones (call before destroy_node)."""
        return self._active is None or self._active.stop_callbacks(timeout_s)

    def _deactivate(self) -> None:
        """Stop the active predictor, if any, and take its entities off the node."""
        if self._active is not None:
            self._active.stop_callbacks()
            self._active.destroy()
            self._active = None

    def _release(self) -> None:
        self._deactivate()
        self._configured = None
