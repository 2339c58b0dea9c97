"""Time conversions: builtin_interfaces Time/Duration, std_msgs/Header, rosgraph_msgs/Clock.

The rest of ngc_ros handles time as integer nanoseconds (exact, totally ordered,
no float rounding); messages carry ``(sec: int32, nanosec: uint32)`` pairs. These
helpers are the only place that converts between the two.
"""

from builtin_interfaces.msg import Duration, Time
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Header

NS_PER_S = 1_000_000_000
_INT32_MAX = 2**31 - 1
_INT32_MIN = -(2**31)
#: The latest time a Time message can carry (int32 seconds, in 2038).
MAX_STAMP_NS = _INT32_MAX * NS_PER_S + NS_PER_S - 1


def nanosec_is_valid(nanosec: int) -> bool:
    """Whether a Time's ``nanosec`` field is in range: a uint32 field can hold up to
    4.29e9, but a time's nanoseconds must stay below one second."""
    return 0 <= nanosec < NS_PER_S


def stamp_from_ns(stamp_ns: int) -> Time:
    """Return the Time message for ``stamp_ns`` nanoseconds since the epoch.

    Raises ValueError for negative stamps or stamps beyond the int32 seconds
    range (year 2038), which a Time message cannot represent.
    """
    stamp_ns = int(stamp_ns)
    if stamp_ns < 0:
        raise ValueError(f'stamp must be >= 0 ns, got {stamp_ns}')
    sec, nanosec = divmod(stamp_ns, NS_PER_S)
    if sec > _INT32_MAX:
        raise ValueError(f'stamp {stamp_ns} ns exceeds the int32 seconds range of a Time')
    return Time(sec=sec, nanosec=nanosec)


def ns_from_stamp(stamp: Time) -> int:
    """Return the integer nanoseconds of a Time message."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def duration_from_seconds(seconds: float) -> Duration:
    """Return the Duration message nearest to ``seconds`` (rounded to 1 ns).

    Negative durations are representable (sec < 0, 0 <= nanosec < 1e9).
    """
    sec, nanosec = divmod(round(float(seconds) * NS_PER_S), NS_PER_S)
    if not _INT32_MIN <= sec <= _INT32_MAX:
        raise ValueError(f'duration {seconds} s exceeds the int32 seconds range of a Duration')
    return Duration(sec=sec, nanosec=nanosec)


def seconds_from_duration(duration: Duration) -> float:
    """Return a Duration message as float seconds."""
    return duration.sec + duration.nanosec / NS_PER_S


def clock_from_ns(stamp_ns: int) -> Clock:
    """Return the rosgraph_msgs/Clock message (``/clock`` topic) for ``stamp_ns``."""
    return Clock(clock=stamp_from_ns(stamp_ns))


def ns_from_clock(msg: Clock) -> int:
    """Return the integer nanoseconds carried by a Clock message."""
    return ns_from_stamp(msg.clock)


def make_header(stamp_ns: int, frame_id: str) -> Header:
    """Return a Header with the given stamp (ns) and coordinate frame."""
    return Header(stamp=stamp_from_ns(stamp_ns), frame_id=frame_id)


def header_fields(header: Header) -> tuple[int, str]:
    """Return ``(stamp_ns, frame_id)`` of a Header."""
    return ns_from_stamp(header.stamp), header.frame_id
