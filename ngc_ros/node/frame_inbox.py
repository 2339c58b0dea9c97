"""Thread-safe hand-over of decoded frames from the subscription to the worker.

The subscription callback must stay cheap so that no frame is lost while the
model runs, so it only appends decoded frames here; the worker drains them all
in arrival order, feeds every one to the core (the buffer needs each frame for
resampling) and then runs one inference per body: latest frame wins.
"""

import threading

from ngc_ros.core.predictor_core import Frame

BodyFrame = tuple[int, Frame]


class FrameInbox:
    """A locked list of (body_id, frame) plus a count of messages received."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._frames: list[BodyFrame] = []
        self._messages = 0

    def put(self, frames: list[BodyFrame]) -> None:
        """Append the frames decoded from one input message."""
        with self._lock:
            self._frames.extend(frames)
            self._messages += 1

    def drain(self) -> list[BodyFrame]:
        """Return and remove every frame put since the previous drain."""
        with self._lock:
            frames, self._frames = self._frames, []
        return frames

    @property
    def messages_received(self) -> int:
        """Input messages received since start-up."""
        with self._lock:
            return self._messages
