"""``predictor``: run the NGC predictor node (``ros2 run ngc_ros predictor``).

Usage: ``predictor --ros-args --params-file params/predictor.yaml``. Exits 0
after SIGINT or SIGTERM at any point, with one INFO line (:mod:`ngc_ros.cli.clean_stop`),
1 when the configuration does not fit (the reason is logged in one FATAL line, e.g. a
tau that differs from the checkpoint's), 2 for a malformed command line.
:func:`run_node` is shared with ``managed_predictor``.

The console script is :mod:`ngc_ros.cli.predictor_entry`, which handles the signals
before this module's imports.
"""

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import argparse
import sys
from collections.abc import Callable
from dataclasses import fields

import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.utilities import remove_ros_args

from ngc_ros.cli import clean_stop
from ngc_ros.node.predictor_node import PredictorNode
from ngc_ros.pipeline.contract import NODE_NAME
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError

_DESCRIPTION = (
    'Predicts human motion and recognises the action from a skeleton stream: subscribes '
    'to the input topic, publishes the predicted trajectory, action label, class scores, '
    'RViz markers and /diagnostics. Configure it with ROS parameters.')


def _parser(prog: str, description: str) -> argparse.ArgumentParser:
    """The command line: no options of its own; the help lists every ROS parameter."""
    lines = [f'  {spec.name} (default {spec.default!r}): {spec.metadata["doc"]}'
             for spec in fields(PredictorParameters)]
    epilog = (f'ROS parameters (node name "{NODE_NAME}"; see params/predictor.yaml):\n'
              + '\n'.join(lines)
              + f'\n\nexample:\n  {prog} --ros-args --params-file params/predictor.yaml'
              f'\n  {prog} --ros-args -p model_path:=model.pt -p input_type:=body_markers')
    return argparse.ArgumentParser(prog=prog, description=description, epilog=epilog,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)


def main(argv: list[str] | None = None) -> int:
    """Run the node until shutdown; return the process exit code."""
    return run_node(argv, 'predictor', _DESCRIPTION, PredictorNode)


def run_node(argv: list[str] | None, prog: str, description: str,
             make_node: Callable[[], Node]) -> int:
    """Parse the command line, build the node and spin it until shutdown; the exit code.

    ``make_node`` raises StartupError when the configuration does not fit (exit 1); the
    node has ``stop_callbacks()``, called before it is destroyed.
    """
    args = [NODE_NAME, *(sys.argv[1:] if argv is None else argv)]
    try:
        _parser(prog, description).parse_args(remove_ros_args(args)[1:])
    except RuntimeError as error:  # rcl's RCLInvalidROSArgsError, e.g. a missing params file
        print(f'{prog}: invalid ROS arguments: {error}', file=sys.stderr)
        return 2
    clean_stop.note_signals()
    rclpy.init(args=args)
    try:
        return _run(make_node)
    except (KeyboardInterrupt, ExternalShutdownException):
        # (neither with note_signals' handler in place; a caller's own handlers may differ)
        return _stopped(starting=False)
    finally:
        rclpy.try_shutdown()


def _run(make_node: Callable[[], Node]) -> int:
    """Build the node and spin it; 1 if the configuration does not fit."""
    try:
        node = make_node()
    except StartupError as error:
        if _stopping():
            return _stopped(starting=True)
        get_logger(NODE_NAME).fatal(str(error))
        return 1
    except Exception:
        if _stopping():  # rclpy calls on the context a signal shut down
            return _stopped(starting=True)
        raise
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        spin_until_stopped(executor, node)
    finally:
        node.stop_callbacks()
        executor.shutdown()
        node.destroy_node()
    return _stopped(starting=False)


def spin_until_stopped(executor: Executor, node: Node) -> None:
    """Spin ``executor`` (which runs ``node``) until a stop signal is noted or its context
    shuts down; at once if either happened already (a signal before rclpy's handlers).

    Not ``executor.spin()``, which ends only when it finds the context shut down right
    after a wait: rclpy's signal thread first triggers the executors' SIGINT guard
    conditions and only then shuts the contexts down, so an executor that wakes and looks
    in between finds its context fine, has nothing to run and waits again, for ever (a
    managed_predictor on a loaded machine hung so after SIGINT, its context shut down and
    the signal noted). Here the noted signal ends the spin too: :mod:`clean_stop`'s
    handler, which Python runs on this thread as soon as the wait returns, triggers a
    guard condition of ``node``, whose (empty) callback makes ``spin_once`` return.

    rclpy calls on a context that a signal has just shut down raise (creating the guard
    condition, or the wait set of the next ``spin_once``): the stop, not an error.
    """
    context = executor.context
    try:
        stop_guard = node.create_guard_condition(lambda: None)
    except Exception:
        if _stopping(context):
            return
        raise
    forget = clean_stop.wake_on_stop(stop_guard.trigger)
    try:
        while not _stopping(context):
            executor.spin_once()
    except ExternalShutdownException:
        pass
    except Exception:
        if not _stopping(context):
            raise
    finally:
        forget()
        node.destroy_guard_condition(stop_guard)


def _stopping(context: Context | None = None) -> bool:
    """Whether a stop signal came or ``context`` (default: rclpy's global one) is down."""
    return clean_stop.received() is not None or not rclpy.ok(context=context)


def _stopped(starting: bool) -> int:
    """Log the stop's one INFO line; exit code 0."""
    get_logger(NODE_NAME).info(clean_stop.stop_line(clean_stop.received(), starting))
    return 0


if __name__ == '__main__':
    sys.exit(main())
