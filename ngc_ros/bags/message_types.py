"""ROS 2 message types by name: the rclpy class, CDR (de)serialisation and the bag schema.

Messages in memory are the rclpy message objects the node itself receives, serialised
with rclpy's own CDR codec (padding made reproducible, see `serialize`). The schema
stored beside them in a bag (the `ros2msg` text with its dependencies, and the RIHS01
type hash) comes from the rosbags Jazzy type store, whose hashes are the ones rosidl
generates for the installed packages.
"""

from __future__ import annotations

import functools
import importlib
from typing import Any

from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore

from ngc_ros.bags.errors import UnknownMessageTypeError

SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'


def type_name_of(message: Any) -> str:
    """The `pkg/msg/Type` name of an rclpy message object (or message class)."""
    cls = message if isinstance(message, type) else type(message)
    package = cls.__module__.split('.', 1)[0]
    return f'{package}/msg/{cls.__name__}'


@functools.cache
def message_class(type_name: str) -> type:
    """Import the rclpy class for `pkg/msg/Type`; unknown names raise a clear error."""
    package, _, name = type_name.partition('/msg/')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError, ValueError):
        raise UnknownMessageTypeError(
            f'message type {type_name!r} is not installed here (no Python module '
            f'{package}.msg with class {name!r})') from None


@functools.cache
def _typestore() -> Any:
    return get_typestore(Stores.ROS2_JAZZY)


@functools.cache
def schema_of(type_name: str) -> tuple[str, str]:
    """(`ros2msg` definition text with dependencies, RIHS01 type hash) for a type name."""
    store = _typestore()
    if type_name not in store.fielddefs:
        raise UnknownMessageTypeError(
            f'message type {type_name!r} is not in the ROS 2 Jazzy type store, so its '
            'definition cannot be written into a bag')
    msgdef, _ = store.generate_msgdef(type_name, ros_version=2)
    return msgdef, store.hash_rihs01(type_name)


def serialize(message: Any) -> bytes:
    """CDR bytes of an rclpy message, with every alignment padding byte zero.

    rclpy's serialiser leaves padding bytes uninitialised, so equal messages can give
    different bytes; decoding and re-encoding through the rosbags type store (same CDR,
    zeroed padding) makes what is written reproducible byte for byte.
    """
    type_name = type_name_of(message)
    store = _typestore()
    raw = serialize_message(message)
    return bytes(store.serialize_cdr(store.deserialize_cdr(raw, type_name), type_name))


def deserialize(data: bytes, type_name: str) -> Any:
    """The rclpy message object of type `type_name` held in CDR `data`."""
    return deserialize_message(data, message_class(type_name))
