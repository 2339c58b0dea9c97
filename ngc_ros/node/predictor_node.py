"""The predictor node: skeleton frames in, predicted motion and action out.

The node declares the parameters, builds the core (loads and checks the model) and
predicts from start-up to shutdown through one
:class:`~ngc_ros.node.active_predictor.ActivePredictor` (subscription, tick worker,
publishers, diagnostics). Its managed twin, which does the same in lifecycle
transitions, is :mod:`ngc_ros.node.managed_predictor_node`.
"""

from rclpy.context import Context
from rclpy.node import Node

from ngc_ros.core.predictor_core import PredictorCore
from ngc_ros.core.thread_pools import limit_blas_threads
from ngc_ros.node.active_predictor import ActivePredictor
from ngc_ros.node.parameters import declare_parameters
from ngc_ros.pipeline.contract import NODE_NAME
from ngc_ros.pipeline.parameters import PredictorParameters
from ngc_ros.pipeline.tick import build_core


class PredictorNode(Node):
    """ROS shell around one PredictionPipeline; raises StartupError for a bad configuration."""

    def __init__(self, context: Context | None = None) -> None:
        """Start up in ``context`` (default: rclpy's global one), parameters from its args."""
        super().__init__(NODE_NAME, context=context)
        self._active: ActivePredictor | None = None
        params = declare_parameters(self, self.get_logger().warning, self._on_parameters)
        core = configured_core(params)
        self._active = ActivePredictor(self, params, core)
        self.get_logger().info(configuration_summary(params, core))

    def stop_callbacks(self, timeout_s: float = 5.0) -> bool:
        """Skip new callbacks and wait for running ones (call before destroy_node)."""
        return self._active.stop_callbacks(timeout_s)

    def _on_parameters(self, params: PredictorParameters) -> None:
        """A runtime set was taken: the active predictor applies it."""
        if self._active is not None:
            self._active.on_parameters(params)


def configured_core(params: PredictorParameters) -> PredictorCore:
    """The core ``params`` configure (the checkpoint loaded and checked), with this
    process's BLAS threads set: the node owns its process. Raises StartupError."""
    limit_blas_threads(params.inference_threads)
    return build_core(params)


def configuration_summary(params: PredictorParameters, core: PredictorCore) -> str:
    """One log line: the model, the input and how it is mapped, the tick, the device."""
    meta = core.runner.meta
    made = core.synthesised_joints
    return (f'{meta.layout} model, tau {meta.tau}, horizon {meta.horizon}, '
            f'{len(meta.class_names)} classes; {params.input_type} input on '
            f'{params.input_topic} ({params.input_layout or meta.layout}, up {params.up_axis}, '
            f'{params.handedness}-handed'
            f'{"; synthesised: " + ", ".join(made) if made else ""}), tick {params.tick_mode}, '
            f'network on {core.runner.device}, topics {params.topic_preset}')
