"""diagnostic_msgs DiagnosticStatus / DiagnosticArray <-> plain Python values.

A status is (name, hardware_id, level, message, values). Values travel as
strings (KeyValue); numbers are written with ``str()`` so that floats round-trip
exactly through ``float()``. Levels are the integers 0 OK, 1 WARN, 2 ERROR,
3 STALE (the message stores them as a one-byte ``bytes``).
"""

from collections.abc import Iterable, Mapping
from typing import NamedTuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from msg_adapters.stamps import make_header, ns_from_stamp

OK, WARN, ERROR, STALE = 0, 1, 2, 3


class StatusFields(NamedTuple):
    """The content of one DiagnosticStatus."""

    name: str
    hardware_id: str
    level: int
    message: str
    values: dict[str, str]


def diagnostic_status(name: str, hardware_id: str, level: int, message: str,
                      values: Mapping[str, object]) -> DiagnosticStatus:
    """Return a DiagnosticStatus; each value is written as ``str(value)``.

    Raises ValueError for a level outside 0..3.
    """
    if not isinstance(level, int) or level not in (OK, WARN, ERROR, STALE):
        raise ValueError(f'diagnostic level must be 0 OK, 1 WARN, 2 ERROR or 3 STALE, '
                         f'got {level!r}')
    return DiagnosticStatus(
        level=bytes([level]), name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=str(key), value=str(value)) for key, value in values.items()])


def status_fields(msg: DiagnosticStatus) -> StatusFields:
    """Return the content of a DiagnosticStatus; ValueError on a repeated key."""
    values = {kv.key: kv.value for kv in msg.values}
    if len(values) != len(msg.values):
        keys = [kv.key for kv in msg.values]
        repeated = sorted({key for key in keys if keys.count(key) > 1})
        raise ValueError(f'diagnostic status {msg.name!r} repeats keys {repeated}')
    return StatusFields(msg.name, msg.hardware_id, msg.level[0], msg.message, values)


def diagnostic_array(statuses: Iterable[DiagnosticStatus], stamp_ns: int) -> DiagnosticArray:
    """Return a DiagnosticArray of ``statuses`` stamped ``stamp_ns``."""
    return DiagnosticArray(header=make_header(stamp_ns, ''), status=list(statuses))


def array_statuses(msg: DiagnosticArray) -> tuple[int, list[StatusFields]]:
    """Return ``(stamp_ns, [status content, ...])`` of a DiagnosticArray."""
    return ns_from_stamp(msg.header.stamp), [status_fields(s) for s in msg.status]
