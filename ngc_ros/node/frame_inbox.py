"""Thread-safe hand-over of decoded input from the subscription to the worker.

The subscription callback must stay cheap so that no frame is lost while the
model runs, so it only appends decoded messages here; the worker drains them
all in arrival order, feeds every frame to the core (its buffer needs each one
for resampling) and then runs one inference per body: latest frame wins.
"""

import threading

from ngc_ros.node.input_decoding import DecodedInput


class FrameInbox:
    """A locked list of decoded messages plus a count of messages received."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._pending: list[DecodedInput] = []
        self._messages = 0

    def put(self, decoded: DecodedInput) -> None:
        """Append one decoded input message."""
        with self._lock:
            self._pending.append(decoded)
            self._messages += 1

    def drain(self) -> list[DecodedInput]:
        """Return and remove every message put since the previous drain, oldest first."""
        with self._lock:
            pending, self._pending = self._pending, []
        return pending

    @property
    def messages_received(self) -> int:
        """Input messages received since start-up."""
        with self._lock:
            return self._messages
