"""``managed_predictor``: the predictor as a managed (lifecycle) node.

Usage: ``managed_predictor --ros-args --params-file params/predictor.yaml``, then drive
it with ``ros2 lifecycle set /predictor configure`` (reads the parameters, loads the
model), ``activate`` (predicts), ``deactivate``, ``cleanup``, ``shutdown``; the
transitions are in :mod:`ngc_ros.node.managed_predictor_node`. Same parameters, topics
and exit codes as ``predictor``, except that a configuration that does not fit fails
the configure transition (logged) instead of ending the process.

A second executable rather than a ``lifecycle`` parameter: the node's kind (its class,
its lifecycle services) must be fixed before any parameter can be read through it, and
a launch file's ``LifecycleNode`` names an executable; the parameter schema, shared
with offline replay, stays the predictor's alone.

The console script is :func:`ngc_ros.cli.predictor_entry.managed_main`, which handles the
stop signals before this module's imports, as for ``predictor``.
"""

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import sys

from ngc_ros.cli.predictor import run_node
from ngc_ros.node.managed_predictor_node import ManagedPredictorNode

_DESCRIPTION = (
    'The predictor as a managed (lifecycle) node: starts unconfigured; configure loads the '
    'model, activate subscribes and publishes as the predictor does, deactivate stops '
    'publishing and keeps the model, cleanup frees it. Configure it with ROS parameters.')


def main(argv: list[str] | None = None) -> int:
    """Run the managed node until shutdown; return the process exit code."""
    return run_node(argv, 'managed_predictor', _DESCRIPTION, ManagedPredictorNode)


if __name__ == '__main__':
    sys.exit(main())
