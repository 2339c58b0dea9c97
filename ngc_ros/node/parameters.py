"""The predictor parameters declared as ROS parameters of the node.

The schema is :class:`ngc_ros.pipeline.parameters.PredictorParameters`; every field
becomes one ROS parameter, and what rclpy read goes through the same
:func:`~ngc_ros.pipeline.parameters.parameters_from_values` as a params file in replay.
A deprecated name is declared beside its successor, without a value of its own, so that
rclpy takes it from the command line or a params file and the schema can warn.

The plain node: a parameter the schema marks read-only gets ``read_only`` in its
descriptor, so rclpy refuses every set of it and ``ros2 param describe`` shows "Read
only" (the description and ``additional_constraints`` give the reason). The others,
which a user tunes while watching (the markers, the diagnostics rate, the label's
threshold and hysteresis, the body cap per message), are checked by the same schema in
an on-set callback (:func:`~ngc_ros.pipeline.parameters.runtime_refusal`: a value out of
range is named with its range, as at start-up) and, once set, handed to the node as the
whole validated parameter set. rclpy still refuses a value of the wrong type itself.

A managed node (:mod:`ngc_ros.node.managed_predictor_node`) reads them at each configure
(:func:`read_parameters`): while it is unconfigured any value the schema accepts is
taken, for the next configure, so no descriptor may carry rclpy's ``read_only`` flag
(rclpy would refuse before any callback); the on-set callback refuses the read-only ones
while it is configured, with what to do instead.
"""

from collections.abc import Callable
from dataclasses import fields

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ngc_ros.pipeline.parameters import (
    DEPRECATED_NAMES,
    RESTART,
    PredictorParameters,
    StartupError,
    parameters_from_values,
    read_only_reason,
    runtime_refusal,
)

_FLOAT_HINT = ' (write floating-point values with a decimal point, e.g. 30.0)'
_STRING_HINT = (" (quote text that YAML reads as something else: a bare y, n, yes, no, on "
                "or off is a boolean, e.g. write up_axis: 'y')")
_SETTABLE = 'settable at runtime, within the range the description gives'
_AT_CONFIGURE = 'read at configure: settable while the node is unconfigured'


def _descriptor(name: str, description: str, managed: bool) -> ParameterDescriptor:
    """The descriptor of parameter ``name``: read-only (the reason), or settable."""
    reason = read_only_reason(name)
    if reason is None:
        return ParameterDescriptor(description=description, additional_constraints=_SETTABLE)
    if managed:
        return ParameterDescriptor(description=description,
                                   additional_constraints=f'{_AT_CONFIGURE} ({reason})')
    return ParameterDescriptor(description=description, read_only=True,
                               additional_constraints=f'read-only: {reason}')


def declare_parameters(node: Node, warn: Callable[[str], None],
                       on_change: Callable[[PredictorParameters], None]) -> PredictorParameters:
    """Declare every parameter on ``node`` (a plain node) and return the validated values.

    ``warn`` is told of deprecated names in use. Raises StartupError naming every
    invalid value. From then on a set of a settable parameter is validated by the
    schema and, once rclpy has set it, ``on_change`` gets the new parameter set;
    read-only ones are refused.
    """
    declare_all(node, on_change)
    return read_parameters(node, warn)


def declare_all(node: Node, on_change: Callable[[PredictorParameters], None],
                locked: Callable[[], str | None] | None = None) -> None:
    """Declare every parameter (and deprecated name) on ``node`` with the values rclpy
    was given. Raises StartupError for a value of the wrong type.

    ``locked`` None: a plain node (read-only parameters flagged for rclpy, every set of
    them refused). Else a managed node: ``locked()`` is, at each set, what a read-only
    parameter needs to change now (None while unconfigured: any value the schema takes).
    After a set, ``on_change`` gets the whole validated parameter set.
    """
    managed = locked is not None
    schema = {spec.name: spec for spec in fields(PredictorParameters)}
    for spec in schema.values():
        # An empty list has no type of its own: declare the string-array type explicitly.
        default = Parameter.Type.STRING_ARRAY if isinstance(spec.default, tuple) else spec.default
        _declare(node, spec.name, default,
                 _descriptor(spec.name, spec.metadata['doc'], managed), spec.default)
    for old, new in DEPRECATED_NAMES.items():
        default = schema[new].default
        _declare(node, old, Parameter.Type.from_parameter_value(default),
                 _descriptor(old, f'deprecated: use {new}', managed), default)

    def check(changes: list[Parameter]) -> SetParametersResult:
        """rclpy's on-set callback: the schema's reason to refuse, if any."""
        reason = runtime_refusal({change.name: change.value for change in changes},
                                 RESTART if locked is None else locked())
        return SetParametersResult(successful=not reason, reason=reason or '')

    def applied(changes: list[Parameter]) -> None:
        """rclpy's post-set callback: the new parameter set to the node."""
        if any(c.name in schema or c.name in DEPRECATED_NAMES for c in changes):
            on_change(read_parameters(node, lambda _: None))

    node.add_on_set_parameters_callback(check)
    node.add_post_set_parameters_callback(applied)


def read_parameters(node: Node, warn: Callable[[str], None]) -> PredictorParameters:
    """The validated values of the parameters :func:`declare_all` declared on ``node``.

    ``warn`` is told of deprecated names in use; raises StartupError naming every
    invalid value.
    """
    names = [spec.name for spec in fields(PredictorParameters)] + list(DEPRECATED_NAMES)
    values = {name: node.get_parameter_or(name).value for name in names}
    # A deprecated name not given has no value: rclpy leaves a type-only declaration unset.
    return parameters_from_values({k: v for k, v in values.items() if v is not None}, warn)


def _declare(node: Node, name: str, default: object, descriptor: ParameterDescriptor,
             schema_default: object) -> None:
    """Declare one parameter; a value of the wrong type is a StartupError with a hint."""
    try:
        node.declare_parameter(name, default, descriptor)
    except InvalidParameterTypeException as error:
        hint = {float: _FLOAT_HINT, str: _STRING_HINT}.get(type(schema_default), '')
        raise StartupError(f'parameter {name} has the wrong type: {error}{hint}') from error
