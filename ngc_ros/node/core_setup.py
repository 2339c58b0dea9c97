"""Start-up of the inference core from the node parameters.

Every way the configuration can fail to fit (unreadable checkpoint, tau or
horizon that differ from the checkpoint's, unknown input layout, unmappable
joints) becomes one StartupError whose message names the values involved.
"""

from msg_adapters.stamps import MAX_STAMP_NS
from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.model.runner import ModelRunner
from ngc_ros.node.parameters import PredictorParameters, StartupError


def build_core(params: PredictorParameters) -> PredictorCore:
    """Load the checkpoint, check it against the parameters and return the core."""
    model = params.model_path or 'the embedded default model'
    try:
        runner = ModelRunner.from_checkpoint(params.model_path or None,
                                             precision=params.precision)
        runner.threads = params.torch_threads
        runner.meta.check_matches(tau=params.tau, horizon=params.horizon)
        return PredictorCore(runner, CoreConfig(
            max_gap_s=params.max_gap_s, input_layout=params.input_layout or None,
            joint_aliases=params.alias_map() or None, up_axis=params.up_axis,
            handedness=params.handedness,
            max_abs_coord_m=params.max_abs_coord_m, max_stamp_ns=MAX_STAMP_NS))
    except ValueError as error:  # CheckpointError, CheckpointMismatch, LayoutError
        raise StartupError(f'cannot use {model}: {error}') from error
