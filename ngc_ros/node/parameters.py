"""The predictor node's ROS parameters: declaration, defaults, validation.

Every parameter is read once at start-up (declared read-only, so a later
``ros2 param set`` is refused rather than silently ignored). The defaults here
are the ones documented in ``params/predictor.yaml``.
"""

from dataclasses import dataclass, field, fields
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidTopicNameException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.validate_topic_name import validate_topic_name

from ngc_ros.core.frame_convention import HANDEDNESS, UP_AXES
from ngc_ros.model.precision import PRECISIONS
from ngc_ros.node.input_decoding import INPUT_TYPES
from ngc_ros.node.qos import QOS_NAMES

TICK_MODES = ('every_frame', 'timer')
_FLOAT_HINT = ' (write floating-point values with a decimal point, e.g. 30.0)'
_STRING_HINT = (" (quote text that YAML reads as something else: a bare y, n, yes, no, on "
                "or off is a boolean, e.g. write up_axis: 'y')")


class StartupError(ValueError):
    """The node cannot start with this configuration; the message says why."""


def _param(default: object, doc: str) -> Any:
    """Return a dataclass field whose metadata carries the parameter's description."""
    return field(default=default, metadata={'doc': doc})


@dataclass(frozen=True)
class PredictorParameters:
    """All parameters of the predictor node (see params/predictor.yaml)."""

    model_path: str = _param('', "checkpoint file; '' = the embedded default model")
    input_topic: str = _param('/human/skeleton', 'skeleton input topic')
    input_type: str = _param('pose_array', f'input message kind, one of {INPUT_TYPES}')
    input_layout: str = _param('', "joint layout of the input (tracker); '' = the "
                                   "checkpoint's layout")
    joint_aliases: tuple[str, ...] = _param(
        (), "'input:model' pairs mapping input joint names onto the model's names")
    up_axis: str = _param('z', "the input frame's up axis, signed: one of "
                               f"{', '.join(UP_AXES)} ('-y': a camera optical frame)")
    handedness: str = _param('right', "the input frame's handedness: 'right' (ROS, "
                                      "cameras) or 'left' (Unity, Unreal)")
    max_abs_coord_m: float = _param(20.0, 'frames with a coordinate beyond this are rejected')
    tau: int = _param(0, "observed frames per inference; 0 = the checkpoint's")
    horizon: int = _param(0, "predicted frames; 0 = the checkpoint's")
    tick_mode: str = _param('every_frame', f'when to infer, one of {TICK_MODES}')
    tick_rate_hz: float = _param(25.0, "inference rate for tick_mode 'timer'")
    max_gap_s: float = _param(0.5, 'a larger gap between input stamps resets the buffer')
    predicted_motion_topic: str = _param('/human/predicted_motion', 'trajectory output')
    action_topic: str = _param('/human/action', 'action label output')
    action_scores_topic: str = _param('/human/action/scores', 'class scores output')
    markers_topic: str = _param('/human/predicted_motion/markers', 'RViz markers output')
    diagnostics_topic: str = _param('/diagnostics', 'diagnostics output')
    diagnostics_rate_hz: float = _param(1.0, 'diagnostics publication rate (steady clock)')
    publish_markers: bool = _param(True, 'publish the RViz marker array')
    marker_lifetime_s: float = _param(0.5, 'markers vanish this long after the last update')
    input_qos: str = _param('sensor_data', f'input reliability, one of {QOS_NAMES}')
    output_qos: str = _param('reliable', f'output reliability, one of {QOS_NAMES}')
    qos_depth: int = _param(10, 'history depth of the input and output topics')
    torch_threads: int = _param(1, 'CPU threads for inference; 0 = torch default')

    # --- reduced-precision inference (ngc_ros.model.precision) ---
    precision: str = _param('float32', f'inference precision, one of {PRECISIONS}; bfloat16 '
                            'and int8 run the Bi-LSTM in reduced precision where the CPU '
                            'has the feature (refused at start-up otherwise)')

    def problems(self) -> list[str]:
        """Return what is wrong with these values (empty when they are usable)."""
        checks = [
            (self.input_type in INPUT_TYPES, 'input_type', f'must be one of {INPUT_TYPES}'),
            (self.tick_mode in TICK_MODES, 'tick_mode', f'must be one of {TICK_MODES}'),
            (self.input_qos in QOS_NAMES, 'input_qos', f'must be one of {QOS_NAMES}'),
            (self.output_qos in QOS_NAMES, 'output_qos', f'must be one of {QOS_NAMES}'),
            (self.tick_rate_hz > 0, 'tick_rate_hz', 'must be > 0'),
            (self.diagnostics_rate_hz > 0, 'diagnostics_rate_hz', 'must be > 0'),
            (self.max_gap_s > 0, 'max_gap_s', 'must be > 0'),
            (self.up_axis in UP_AXES, 'up_axis', f'must be one of {UP_AXES}'),
            (self.handedness in HANDEDNESS, 'handedness', f'must be one of {HANDEDNESS}'),
            (self.max_abs_coord_m > 0, 'max_abs_coord_m', 'must be > 0'),
            (self.marker_lifetime_s >= 0, 'marker_lifetime_s', 'must be >= 0'),
            (self.qos_depth >= 1, 'qos_depth', 'must be >= 1'),
            (self.tau >= 0, 'tau', 'must be >= 0'),
            (self.horizon >= 0, 'horizon', 'must be >= 0'),
            (self.torch_threads >= 0, 'torch_threads', 'must be >= 0'),
            (self.precision in PRECISIONS, 'precision', f'must be one of {PRECISIONS}'),
            (all(alias.count(':') == 1 for alias in self.joint_aliases), 'joint_aliases',
             "entries must look like 'input_joint:model_joint'"),
        ]
        checks.extend((_is_topic_name(getattr(self, spec.name)), spec.name,
                       'must be a valid ROS topic name')
                      for spec in fields(self) if spec.name.endswith('_topic'))
        return [f'{name} {requirement} (got {getattr(self, name)!r})'
                for ok, name, requirement in checks if not ok]

    def alias_map(self) -> dict[str, str]:
        """Return joint_aliases as {input joint name: model joint name}."""
        return dict(alias.split(':') for alias in self.joint_aliases)


def _is_topic_name(name: str) -> bool:
    """Whether ``name`` is a valid (absolute or relative) ROS topic name."""
    try:
        return validate_topic_name(name)
    except InvalidTopicNameException:
        return False


def declare_parameters(node: Node) -> PredictorParameters:
    """Declare every parameter on ``node`` and return the validated values.

    Raises StartupError naming every invalid value.
    """
    values = {}
    for spec in fields(PredictorParameters):
        descriptor = ParameterDescriptor(description=spec.metadata['doc'], read_only=True)
        # An empty list has no type of its own: declare the string-array type explicitly.
        default = Parameter.Type.STRING_ARRAY if isinstance(spec.default, tuple) else spec.default
        try:
            value = node.declare_parameter(spec.name, default, descriptor).value
        except InvalidParameterTypeException as error:
            hint = {float: _FLOAT_HINT, str: _STRING_HINT}.get(type(spec.default), '')
            message = f'parameter {spec.name} has the wrong type: {error}{hint}'
            raise StartupError(message) from error
        values[spec.name] = tuple(value or ()) if isinstance(spec.default, tuple) else value
    parameters = PredictorParameters(**values)
    problems = parameters.problems()
    if problems:
        raise StartupError('invalid parameters: ' + '; '.join(problems))
    return parameters
