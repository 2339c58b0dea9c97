"""``predictor``: run the NGC predictor node (``ros2 run ngc_ros predictor``).

Usage: ``predictor --ros-args --params-file params/predictor.yaml``. Exits 0
after SIGINT or SIGTERM, 1 when the configuration does not fit (the reason is
logged, e.g. a tau that differs from the checkpoint's).
"""

import sys

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.logging import get_logger

from ngc_ros.node.parameters import StartupError
from ngc_ros.node.predictor_node import NODE_NAME, PredictorNode

# The input subscription, the worker group and rclpy's own services each get a thread.
EXECUTOR_THREADS = 3


def main(argv: list[str] | None = None) -> int:
    """Run the node until shutdown; return the process exit code."""
    rclpy.init(args=sys.argv if argv is None else [NODE_NAME, *argv])
    try:
        return _run()
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0  # SIGINT / SIGTERM (even during start-up): a normal way to stop
    finally:
        rclpy.try_shutdown()


def _run() -> int:
    """Build the node and spin it; 1 if the configuration does not fit."""
    try:
        node = PredictorNode()
    except StartupError as error:
        get_logger(NODE_NAME).fatal(str(error))
        return 1
    executor = MultiThreadedExecutor(num_threads=EXECUTOR_THREADS)
    executor.add_node(node)
    try:
        executor.spin()
    finally:
        executor.shutdown()
        node.destroy_node()
    return 0
