"""The list of tracked body ids as a std_msgs/String: REP-155's ``/humans/bodies/tracked``.

REP-155 publishes that list as ``hri_msgs/IdsList`` (a header and ``string[] ids``), a
package that is not available as a wheel. The standard type closest to it is
``std_msgs/String``: the ids joined by commas (ids are topic-name tokens, so no id holds
a comma), the empty string when no body is tracked. A consumer splits it back with
:func:`body_ids_from_message`.
"""

from collections.abc import Sequence

from std_msgs.msg import String

from msg_adapters.action import label_cdr

ID_SEPARATOR = ','


def body_ids_message(ids: Sequence[str]) -> String:
    """Return the String listing ``ids``; raises ValueError for an id holding the separator."""
    return String(data=_joined(ids))


def body_ids_cdr(ids: Sequence[str]) -> bytes:
    """Return :func:`body_ids_message` serialised."""
    return label_cdr(_joined(ids))


def body_ids_from_message(msg: String) -> list[str]:
    """Return the ids listed in a String message (none for the empty string)."""
    return msg.data.split(ID_SEPARATOR) if msg.data else []


def _joined(ids: Sequence[str]) -> str:
    if any(ID_SEPARATOR in body_id or not body_id for body_id in ids):
        raise ValueError(f'body ids must be non-empty and free of {ID_SEPARATOR!r}: {ids}')
    return ID_SEPARATOR.join(ids)
