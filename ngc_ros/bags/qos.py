"""Offered QoS profiles as rosbag2 stores them, and back to rclpy profiles for playback.

rosbag2 (metadata version 9, ROS 2 Jazzy) keeps, per topic, the list of QoS profiles the
recorded publishers offered, as mappings with policy names (`keep_last`, `reliable`, ...)
and durations as `{sec, nsec}`. Version 8 bags store the same list as a YAML string with
the rmw enum integers instead of names; both are read.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

# RMW_DURATION_INFINITE, split the way rosbag2 writes it.
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
# Durations this long are "infinite" whatever sentinel the rmw layer reported them with.
_INFINITE_FROM_S = 2**31 - 1

OfferedQos = dict[str, Any]


class QosFormatError(ValueError):
    """Offered QoS metadata that is no list of profiles (a damaged or foreign bag)."""

DEFAULT_OFFERED_QOS: OfferedQos = {
    'history': 'keep_last',
    'depth': 10,
    'reliability': 'reliable',
    'durability': 'volatile',
    'deadline': dict(_INFINITE),
    'lifespan': dict(_INFINITE),
    'liveliness': 'automatic',
    'liveliness_lease_duration': dict(_INFINITE),
    'avoid_ros_namespace_conventions': False,
}
"""What a plain `create_publisher(type, topic, 10)` offers; used for generated bags."""


def _duration(value: Duration) -> dict[str, int]:
    if value.nanoseconds >= _INFINITE_FROM_S * 10**9:
        return dict(_INFINITE)
    return {'sec': value.nanoseconds // 10**9, 'nsec': value.nanoseconds % 10**9}


def offered_qos_of(profile: QoSProfile) -> OfferedQos:
    """The rosbag2 v9 mapping for an rclpy profile (e.g. a discovered publisher's)."""
    return {
        'history': HistoryPolicy(profile.history).short_key,
        'depth': int(profile.depth),
        'reliability': ReliabilityPolicy(profile.reliability).short_key,
        'durability': DurabilityPolicy(profile.durability).short_key,
        'deadline': _duration(profile.deadline),
        'lifespan': _duration(profile.lifespan),
        'liveliness': LivelinessPolicy(profile.liveliness).short_key,
        'liveliness_lease_duration': _duration(profile.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def _policy(enum: type, value: str | int) -> Any:
    """A policy enum member from a v9 name or a v8 integer."""
    return enum(value if isinstance(value, int) else enum.get_from_short_key(value))


def parse_offered_qos(value: str | Iterable[Mapping[str, Any]] | None) -> list[OfferedQos]:
    """Normalise a v8 (YAML string, integer enums) or v9 (list, names) entry to v9 mappings.

    Raises `QosFormatError`, saying what is wrong, for anything else.
    """
    try:
        items = yaml.safe_load(value) if isinstance(value, str) else value
        normalised = []
        for item in items or ():
            entry = dict(item)
            for key, enum in (('history', HistoryPolicy), ('reliability', ReliabilityPolicy),
                              ('durability', DurabilityPolicy), ('liveliness', LivelinessPolicy)):
                entry[key] = _policy(enum, entry[key]).short_key
            normalised.append(entry)
    except KeyError as err:
        raise QosFormatError(f'offered QoS profiles lack the policy {err}') from None
    except (yaml.YAMLError, TypeError, ValueError, AttributeError) as err:
        raise QosFormatError(f'offered QoS profiles unreadable ({err})') from None
    return normalised


def playback_profile(offered: Iterable[OfferedQos]) -> QoSProfile:
    """The publisher profile for replaying a topic, as `ros2 bag play` chooses it.

    Reliable and transient-local only if every recorded publisher offered them, so that
    every subscriber the original publishers could serve is served again. Deadline,
    lifespan and liveliness are left at their defaults: playback does not reproduce them.
    """
    offered = list(offered) or [DEFAULT_OFFERED_QOS]
    reliable = all(p['reliability'] == 'reliable' for p in offered)
    latched = all(p['durability'] == 'transient_local' for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(int(p['depth']) for p in offered) or DEFAULT_OFFERED_QOS['depth'],
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def recording_profile(offered: Iterable[OfferedQos]) -> QoSProfile:
    """The subscription profile that matches every publisher offering `offered`.

    Best effort as soon as one publisher is best effort (a reliable subscription would not
    match it); transient local only if all are, to receive latched samples.
    """
    profile = playback_profile(offered)
    profile.depth = max(profile.depth, 100)
    return profile
