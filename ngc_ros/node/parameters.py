"""The predictor parameters declared as ROS parameters of the node.

The schema is :class:`ngc_ros.pipeline.parameters.PredictorParameters`; every field
becomes one ROS parameter, and what rclpy read goes through the same
:func:`~ngc_ros.pipeline.parameters.parameters_from_values` as a params file in replay.
A deprecated name is declared beside its successor, without a value of its own, so that
rclpy takes it from the command line or a params file and the schema can warn.

Every parameter is read once at start-up, so a later ``ros2 param set`` is refused
rather than silently ignored. The refusal comes from the schema
(:func:`~ngc_ros.pipeline.parameters.runtime_refusal`), through an on-set callback: a
value out of range is named with its range, as at start-up. rclpy's ``read_only`` flag
would refuse every set before any callback could see its value, so the descriptors say
read-only in their ``additional_constraints`` instead; rclpy still refuses a value of
the wrong type itself.

A managed node (:mod:`ngc_ros.node.managed_predictor_node`) declares them the same way
(:func:`declare_all`) but reads them at each configure (:func:`read_parameters`): while
it is unconfigured a set of a value the schema accepts is taken, for the next configure.
"""

from collections.abc import Callable
from dataclasses import fields

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ngc_ros.pipeline.parameters import (
    DEPRECATED_NAMES,
    READ_ONCE,
    PredictorParameters,
    StartupError,
    parameters_from_values,
    runtime_refusal,
)

_FLOAT_HINT = ' (write floating-point values with a decimal point, e.g. 30.0)'
_STRING_HINT = (" (quote text that YAML reads as something else: a bare y, n, yes, no, on "
                "or off is a boolean, e.g. write up_axis: 'y')")
_READ_ONCE = 'read once at start-up: a set while the node runs is refused'
#: The ``additional_constraints`` of a managed node's parameters.
AT_CONFIGURE_CONSTRAINT = 'read at configure: settable while the node is unconfigured'


def declare_parameters(node: Node, warn: Callable[[str], None]) -> PredictorParameters:
    """Declare every parameter on ``node`` and return the validated values.

    ``warn`` is told of deprecated names in use. Raises StartupError naming every
    invalid value. From then on the node refuses every set of these parameters with
    the schema's reason.
    """
    declare_all(node)
    return read_parameters(node, warn)


def declare_all(node: Node, read: Callable[[], str | None] = lambda: READ_ONCE,
                constraint: str = _READ_ONCE) -> None:
    """Declare every parameter (and deprecated name) on ``node`` with the values rclpy
    was given, and refuse every set with ``read()``, why they cannot change now (after
    the name); while it is None, only values the schema rejects. ``constraint`` is what
    the descriptors say. Raises StartupError for a value of the wrong type."""
    schema = {spec.name: spec for spec in fields(PredictorParameters)}
    for spec in schema.values():
        descriptor = ParameterDescriptor(description=spec.metadata['doc'],
                                         additional_constraints=constraint)
        # An empty list has no type of its own: declare the string-array type explicitly.
        default = Parameter.Type.STRING_ARRAY if isinstance(spec.default, tuple) else spec.default
        _declare(node, spec.name, default, descriptor, spec.default)
    for old, new in DEPRECATED_NAMES.items():
        default = schema[new].default
        descriptor = ParameterDescriptor(description=f'deprecated: use {new}',
                                         additional_constraints=constraint)
        _declare(node, old, Parameter.Type.from_parameter_value(default), descriptor, default)

    def refuse(changes: list[Parameter]) -> SetParametersResult:
        """rclpy's on-set callback: the schema's reason, or success (``use_sim_time``)."""
        reason = runtime_refusal({change.name: change.value for change in changes}, read())
        return SetParametersResult(successful=reason is None, reason=reason or '')

    node.add_on_set_parameters_callback(refuse)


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
