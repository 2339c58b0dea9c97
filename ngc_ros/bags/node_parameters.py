"""The predictor node's parameters read from a ROS 2 params file, without starting ROS.

Offline replay must run with exactly the values the node would get from
`--ros-args --params-file FILE`: the file's `ros__parameters` of the node (`predictor`,
`/predictor` or the wildcard `/**`, merged in that order of precedence) fill the node's
own `PredictorParameters`, which also validates them.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import yaml

from ngc_ros.bags.errors import BagNotFoundError, ConfigurationError
from ngc_ros.node.parameters import PredictorParameters
from ngc_ros.node.predictor_node import NODE_NAME

# Parameters every rclpy node has; they do not concern the prediction.
_NODE_BUILTINS = frozenset({'use_sim_time', 'start_type_description_service'})


def _node_section(document: Any, path: Path) -> dict[str, Any]:
    """The merged `ros__parameters` that apply to the predictor node."""
    if not isinstance(document, dict):
        raise ConfigurationError(f'{path}: not a ROS 2 params file (no node mapping)')
    merged: dict[str, Any] = {}
    for key in ('/**', f'/{NODE_NAME}', NODE_NAME):  # later keys win, as in rcl
        section = document.get(key) or {}
        merged.update(section.get('ros__parameters') or {})
    if not merged:
        raise ConfigurationError(f'{path}: no ros__parameters for node {NODE_NAME!r} '
                                 f'(expected a {NODE_NAME}: or /**: section)')
    return merged


def _typed(name: str, value: Any, default: Any) -> Any:
    """`value` if it has the parameter's type (as strictly as rclpy checks it), else raise."""
    if isinstance(default, tuple):
        if isinstance(value, list) and all(isinstance(v, str) for v in value):
            return tuple(value)
    elif type(value) is type(default):
        return value
    wanted = 'string array' if isinstance(default, tuple) else type(default).__name__
    raise ConfigurationError(f'parameter {name} must be of type {wanted}, got {value!r}')


def load_parameters(params_file: str | Path | None = None,
                    model_path: str | None = None) -> PredictorParameters:
    """Parameters from `params_file` (default: the node's defaults), `model_path` on top."""
    values: dict[str, Any] = {}
    if params_file is not None:
        path = Path(params_file)
        if not path.is_file():
            raise BagNotFoundError(f'{path}: no such params file')
        try:
            values = _node_section(yaml.safe_load(path.read_text()), path)
        except yaml.YAMLError as err:
            raise ConfigurationError(f'{path}: not valid YAML ({err})') from None
    known = {f.name: f for f in dataclasses.fields(PredictorParameters)}
    unknown = sorted(set(values) - set(known) - _NODE_BUILTINS)
    if unknown:
        raise ConfigurationError(f'{params_file}: unknown parameters {unknown}')
    chosen = {name: _typed(name, value, known[name].default)
              for name, value in values.items() if name in known}
    if model_path is not None:
        chosen['model_path'] = model_path
    parameters = PredictorParameters(**chosen)
    problems = parameters.problems()
    if problems:
        raise ConfigurationError('invalid parameters: ' + '; '.join(problems))
    return parameters
