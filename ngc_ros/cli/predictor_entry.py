"""The ``predictor`` and ``managed_predictor`` console scripts: stop signals handled before
the imports that take seconds.

A user may stop the node while Python still imports torch and rclpy; so each script's
first act is :func:`ngc_ros.cli.clean_stop.exit_on_signals`, and only then are the node
and its libraries imported (:mod:`ngc_ros.cli.predictor`,
:mod:`ngc_ros.cli.managed_predictor`). The handlers go in here, when the script runs, not
when a module is imported: a test importing the predictor in its own process keeps its
own Ctrl-C.
"""

from ngc_ros.cli import clean_stop
from ngc_ros.pipeline.contract import NODE_NAME  # (no imports of its own)


def main() -> int:
    """Run the predictor (:func:`ngc_ros.cli.predictor.main`), signals handled from now on."""
    clean_stop.exit_on_signals(NODE_NAME)
    from ngc_ros.cli.predictor import main as run_predictor  # seconds of imports

    return run_predictor()


def managed_main() -> int:
    """Run the managed predictor (:func:`ngc_ros.cli.managed_predictor.main`), likewise."""
    clean_stop.exit_on_signals(NODE_NAME)
    from ngc_ros.cli.managed_predictor import main as run_managed  # seconds of imports

    return run_managed()
