"""One rclpy context with one node, spun in the calling thread, for the bag tools.

Recording and playback both wait in `spin_for` / `spin_until`, so subscription callbacks
run while the tools pace themselves. Ctrl-C and SIGTERM (rclpy's signal handlers shut the
context down) surface as one of `STOP_REQUESTS`, which the tools treat as "finish now".
"""

from __future__ import annotations

import time
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

STOP_REQUESTS = (KeyboardInterrupt, ExternalShutdownException)


class RosSession:
    """rclpy's default context initialised with a node named `name`, and shut down on exit.

    The default context is the one for which rclpy installs its SIGINT/SIGTERM handlers.
    """

    def __init__(self, name: str) -> None:
        rclpy.init()
        self.node = Node(name)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)

    def __enter__(self) -> RosSession:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def spin_for(self, seconds: float) -> None:
        """Run callbacks for `seconds` of wall time (forever if infinite)."""
        deadline = time.monotonic() + seconds
        while (remaining := deadline - time.monotonic()) > 0:
            if not rclpy.ok():
                raise ExternalShutdownException()
            self._executor.spin_once(timeout_sec=min(remaining, 0.1))

    def spin_until(self, condition: Callable[[], bool], timeout_s: float) -> bool:
        """Run callbacks until `condition()` holds or `timeout_s` passes; whether it held."""
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() >= deadline:
                return False
            self.spin_for(0.05)
        return True

    def close(self) -> None:
        """Destroy the node and shut the context down (idempotent)."""
        self._executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()
