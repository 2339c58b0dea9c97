"""A ring buffer of stamped frames for one tracked body, bounded by time and by count.

It judges each frame's stamp and frame id against what it holds (the stamp disorder
policy). A frame whose stamp is not newer than the newest frame's, but at most
``max_gap_s`` older, is dropped (:meth:`FrameBuffer.drop_reason`: ``stamp_repeat`` for
the newest stamp again, ``stamp_late`` for an older one): small disorder (frames swapped
in transit, a message delivered twice, a second publisher a little behind) costs only
those frames. A real jump resets the buffer (:meth:`FrameBuffer.reset_reason`): a stamp
more than ``max_gap_s`` older than the newest (``stamp_backwards``: a restarted tracker
or a looped bag), a gap longer than ``max_gap_s`` (``gap``) or a changed frame id; the
new frame starts it again. The one tolerance serves both directions: stamps within
``max_gap_s`` of each other belong to one stream by the parameter's own definition, and
after a backwards step within it the frames lost are at most ``max_gap_s`` worth, what a
forward gap of that length already costs.

Trimming by time alone does not bound memory: stamps that creep forward (1 µs per
frame, say) never age out of the span. So the buffer also holds at most
``max_frames`` frames, dropping the oldest; the caller sizes it for the highest
plausible input rate, so a real stream never reaches it.

:func:`window_times` is the model's sample grid over a buffer: tau times ending at the
newest frame, one model frame period apart, onto which the frames are resampled.
"""
from __future__ import annotations

from collections import deque

import numpy as np

from ngc_ros.core.stacked_rows import Rows

#: The highest input rate a tracker plausibly publishes at (Hz): it sizes the buffers,
#: and one period of it is the shortest ``max_gap_s`` the parameters accept.
MAX_INPUT_RATE_HZ = 500.0


class FrameBuffer:
    """Frames of one body, oldest first, trimmed to the span inference needs and to a count."""

    def __init__(self, span_s: float, max_gap_s: float, max_frames: int) -> None:
        if max_frames < 2:
            raise ValueError(f'max_frames must be >= 2 (got {max_frames})')
        self.span_ns = int(round(span_s * 1e9))
        self.max_gap_ns = int(round(max_gap_s * 1e9))
        self.max_frames = max_frames
        self._stamps: deque[int] = deque()
        self._frames = Rows()          # (N, 3) per stamp, kept stacked
        self.frame_id = ''

    def __len__(self) -> int:
        return len(self._stamps)

    @property
    def newest_ns(self) -> int | None:
        """Stamp of the newest frame, None when empty."""
        return self._stamps[-1] if self._stamps else None

    @property
    def covered_ns(self) -> int:
        """Time between the oldest and the newest buffered frame."""
        return self._stamps[-1] - self._stamps[0] if self._stamps else 0

    def drop_reason(self, stamp_ns: int) -> str | None:
        """Why a frame must be dropped, leaving the buffer as it is, or None.

        'stamp_repeat': the newest frame's stamp again; 'stamp_late': older than the
        newest by at most ``max_gap_s``. Either way the frame cannot extend the buffer
        (resampling needs increasing stamps) and is no reason to throw it away.
        """
        if not self._stamps:
            return None
        newest = self._stamps[-1]
        if stamp_ns == newest:
            return 'stamp_repeat'
        if newest - self.max_gap_ns <= stamp_ns < newest:
            return 'stamp_late'
        return None

    def reset_reason(self, stamp_ns: int, frame_id: str) -> str | None:
        """Why adding this frame (one :meth:`drop_reason` keeps) must reset the buffer,
        or None."""
        if not self._stamps:
            return None
        newest = self._stamps[-1]
        if stamp_ns < newest:
            return 'stamp_backwards'
        if stamp_ns - newest > self.max_gap_ns:
            return 'gap'
        if frame_id != self.frame_id:
            return 'frame_id_changed'
        return None

    def frames_newer_than(self, stamp_ns: int) -> int:
        """How many buffered frames have a later stamp than ``stamp_ns``."""
        count = 0
        for stamp in reversed(self._stamps):
            if stamp <= stamp_ns:
                break
            count += 1
        return count

    def clear(self) -> None:
        """Drop every frame."""
        self._stamps.clear()
        self._frames = Rows()          # views handed out keep the old rows

    def append(self, stamp_ns: int, joints: np.ndarray, frame_id: str) -> int:
        """Add a validated frame, drop frames no window can reach any more; return overflow.

        One frame older than the span is kept so interpolation at the window's
        oldest sample time always has a left neighbour. Beyond that, frames still
        within the span are dropped, oldest first, while more than ``max_frames``
        are held: their number (0 or 1) is returned, for the caller to count.
        """
        self._stamps.append(stamp_ns)
        self._frames.append((np.asarray(joints),))
        self.frame_id = frame_id
        cutoff = stamp_ns - self.span_ns
        while len(self._stamps) > 2 and self._stamps[1] <= cutoff:
            self._drop_oldest()
        overflow = 0
        while len(self._stamps) > self.max_frames:
            self._drop_oldest()
            overflow += 1
        return overflow

    def _drop_oldest(self) -> None:
        self._stamps.popleft()
        self._frames.drop_front(1)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """(stamps (M,) int64, frames (M, N, 3) read-only: the buffer's own rows, which
        later frames never overwrite)."""
        (frames,) = self._frames.columns()
        frames.flags.writeable = False
        return np.fromiter(self._stamps, np.int64, len(self._stamps)), frames


def window_times(newest_ns: int, count: int, period_s: float) -> np.ndarray:
    """``count`` sample times (ns, int64) ending at ``newest_ns``, ``period_s`` apart."""
    steps = np.arange(count - 1, -1, -1, dtype=np.float64)
    return newest_ns - np.rint(steps * period_s * 1e9).astype(np.int64)
