"""Read ROS 2 bags: rosbag2 directories (MCAP or SQLite storage) and bare `.mcap` files.

MCAP data is read sequentially with the `mcap` library's stream reader, so a bag whose
end is missing (a recorder that was killed, a copy cut short) still yields every message
before the damage; the iterator then raises `BagCorruptError`, which says how far it got.
SQLite and compressed rosbag2 bags are read through `rosbags`. Payloads stay CDR bytes
until `BagMessage.decode` turns them into the rclpy message the node would receive.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import struct
import zlib
from collections.abc import Collection, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO, Protocol

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2 import ReaderError
from rosbags.rosbag2.metadata import dump_qos_v9
from zstandard import ZstdError

from ngc_ros.bags.errors import (
    BagCorruptError,
    BagFormatError,
    BagNotFoundError,
    MissingTopicError,
    TopicTypeError,
)
from ngc_ros.bags.message_types import MESSAGE_ENCODING, deserialize
from ngc_ros.bags.qos import OfferedQos, QosFormatError, parse_offered_qos

METADATA_FILE = 'metadata.yaml'

# What the mcap parsers raise on bytes that end early or do not parse.
_DAMAGE_ERRORS = (McapError, EOFError, ValueError, KeyError, IndexError, RuntimeError,
                  struct.error, ZstdError)


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag. `message_count` is None when the bag carries no index to tell."""

    name: str
    type_name: str
    message_count: int | None
    offered_qos: tuple[OfferedQos, ...] = ()


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: where and when it was logged, and its CDR payload."""

    topic: str
    type_name: str
    log_time_ns: int
    data: bytes

    def decode(self) -> Any:
        """The rclpy message object; a payload that does not parse is a `BagFormatError`."""
        try:
            return deserialize(self.data, self.type_name)
        except (RuntimeError, ValueError) as err:
            raise BagFormatError(f'message on {self.topic} at {self.log_time_ns} ns is not a '
                                 f'valid {self.type_name}: {err}') from None


class _Storage(Protocol):
    incomplete: bool
    """Set by `topics()` when damage kept it from seeing the whole bag."""

    def topics(self) -> dict[str, TopicInfo]: ...

    def messages(self, topics: Collection[str]) -> Iterator[BagMessage]: ...


class McapFiles:
    """The messages of one or more MCAP files, read in file order."""

    def __init__(self, files: list[Path]) -> None:
        self.files = files
        self.incomplete = False

    def topics(self) -> dict[str, TopicInfo]:
        """Every topic of every file; a topic in several files counts all their messages."""
        found: dict[str, TopicInfo] = {}
        for path in self.files:
            with path.open('rb') as stream:
                try:
                    indexed = _indexed_topics(stream, path)
                    if indexed is None:
                        indexed, damaged = _scanned_topics(stream)
                        self.incomplete |= damaged
                except QosFormatError as err:
                    raise BagFormatError(f'{path}: {err}') from None
            for name, info in indexed.items():
                found[name] = info if name not in found else _merged(found[name], info, path)
        return found

    def messages(self, topics: Collection[str]) -> Iterator[BagMessage]:
        read = 0
        for path in self.files:
            schemas: dict[int, Schema] = {}
            channels: dict[int, Channel] = {}
            with path.open('rb') as stream:
                records = StreamReader(stream, validate_crcs=True).records
                while True:
                    try:
                        record = next(records)
                    except StopIteration:
                        break
                    except _DAMAGE_ERRORS as err:
                        raise _damage(path, stream, read, err) from None
                    if isinstance(record, Schema):
                        schemas[record.id] = record
                    elif isinstance(record, Channel):
                        channels[record.id] = record
                    elif isinstance(record, Message):
                        read += 1
                        channel = channels.get(record.channel_id)
                        if channel is None or channel.topic not in topics:
                            continue
                        yield BagMessage(channel.topic, channel_type_name(channel, schemas),
                                         record.log_time, record.data)


def _merged(earlier: TopicInfo, later: TopicInfo, path: Path) -> TopicInfo:
    """One topic seen in an earlier file and again in `path`: the sum of its messages.

    The count is unknown (None) if either file could not tell; the offered QoS is the
    first file's. A topic whose type changes from file to file is a `BagFormatError`.
    """
    if later.type_name != earlier.type_name:
        raise BagFormatError(f'{path.parent}: topic {earlier.name!r} has type '
                             f'{earlier.type_name} in an earlier file but {later.type_name} '
                             f'in {path.name}')
    counts = (earlier.message_count, later.message_count)
    total = None if None in counts else sum(counts)
    return dataclasses.replace(earlier, message_count=total)


def _damage(path: Path, stream: BinaryIO, read: int, err: Exception) -> BagCorruptError:
    """Describe where and why sequential reading of an MCAP file stopped."""
    offset = stream.tell()
    size = path.stat().st_size
    truncated = isinstance(err, EndOfFile) or offset >= size
    reason = str(err) or type(err).__name__
    if truncated:
        reason = f'file ends after {size} bytes, inside a record'
    return BagCorruptError(path, messages_read=read, offset=offset, truncated=truncated,
                           reason=reason)


def channel_type_name(channel: Channel, schemas: dict[int, Schema]) -> str:
    """The ROS type of a channel; non-CDR channels get a name no ROS type can match."""
    schema = schemas.get(channel.schema_id)
    name = schema.name if schema is not None else '(no schema)'
    if channel.message_encoding == MESSAGE_ENCODING:
        return name
    return f'{name} ({channel.message_encoding or "no"} encoding)'


def _topic_info(channel: Channel, schemas: dict[int, Schema], count: int | None) -> TopicInfo:
    """A channel's topic; QoS metadata that is no QoS list is a `QosFormatError`."""
    try:
        qos = parse_offered_qos(channel.metadata.get('offered_qos_profiles'))
    except QosFormatError as err:
        raise QosFormatError(f'topic {channel.topic!r}: {err}') from None
    return TopicInfo(channel.topic, channel_type_name(channel, schemas), count, tuple(qos))


# The footer: opcode, length, summary_start, summary_offset_start, summary_crc; then magic.
_FOOTER = struct.Struct('<BQQQI')
_FOOTER_FROM_END = _FOOTER.size + 8


def summary_is_intact(stream: BinaryIO) -> bool:
    """Whether the summary section matches the CRC its footer records (True if none is).

    The `mcap` reader does not check it, so a damaged summary would be believed.
    Leaves the stream at its start.
    """
    try:
        return _summary_crc_matches(stream)
    finally:
        stream.seek(0)


def _summary_crc_matches(stream: BinaryIO) -> bool:
    """`summary_is_intact`, leaving the stream anywhere."""
    stream.seek(0, io.SEEK_END)
    size = stream.tell()
    if size < _FOOTER_FROM_END:
        return True
    stream.seek(size - _FOOTER_FROM_END)
    _, _, summary_start, _, summary_crc = _FOOTER.unpack(stream.read(_FOOTER.size))
    if summary_start == 0 or summary_crc == 0 or summary_start > size - _FOOTER_FROM_END:
        return True
    stream.seek(summary_start)
    covered = stream.read(size - 12 - summary_start)  # up to the CRC field itself
    return zlib.crc32(covered) == summary_crc


def _indexed_topics(stream: BinaryIO, path: Path) -> dict[str, TopicInfo] | None:
    """Topics from the summary section, or None if the file has none (or lost it).

    A summary that fails its CRC is a `BagFormatError`: nothing in it can be trusted.
    """
    if not summary_is_intact(stream):
        raise BagFormatError(f'{path}: corrupt summary section (CRC mismatch); '
                             'replay --salvage reads the messages without it')
    try:
        summary = make_reader(stream).get_summary()
    except (*_DAMAGE_ERRORS, OSError):
        return None
    if summary is None or summary.statistics is None:
        return None
    counts = summary.statistics.channel_message_counts
    return {ch.topic: _topic_info(ch, summary.schemas, counts.get(ch.id, 0))
            for ch in summary.channels.values()}


def _scanned_topics(stream: BinaryIO) -> tuple[dict[str, TopicInfo], bool]:
    """Topics found by reading the file front to back up to any damage; damage found?"""
    stream.seek(0)
    schemas: dict[int, Schema] = {}
    found: dict[str, TopicInfo] = {}
    try:
        for record in StreamReader(stream).records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                found[record.topic] = _topic_info(record, schemas, None)
    except _DAMAGE_ERRORS:
        return found, True  # messages() says where and why, as it loses data there
    return found, False


class _RosbagsBag:
    """SQLite3 or compressed rosbag2 bags, which the `rosbags` reader handles."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.incomplete = False  # rosbags refuses damaged bags outright

    def _open(self) -> RosbagsReader:
        try:
            reader = RosbagsReader(self.path)
            reader.open()
        except (ReaderError, ValueError, OSError) as err:
            raise BagFormatError(f'{self.path}: not a readable rosbag2 bag: {err}') from None
        return reader

    def topics(self) -> dict[str, TopicInfo]:
        reader = self._open()
        try:
            return {c.topic: TopicInfo(c.topic, c.msgtype, c.msgcount,
                                       tuple(dump_qos_v9(c.ext.offered_qos_profiles)))
                    for c in reader.connections}
        finally:
            reader.close()

    def messages(self, topics: Collection[str]) -> Iterator[BagMessage]:
        reader = self._open()
        try:
            selected = [c for c in reader.connections if c.topic in topics]
            for connection, stamp, data in reader.messages(connections=selected):
                yield BagMessage(connection.topic, connection.msgtype, stamp, bytes(data))
        except ReaderError as err:
            raise BagFormatError(f'{self.path}: {err}') from None
        finally:
            reader.close()


def _open_storage(path: Path) -> _Storage:
    """Work out what kind of bag `path` is and return the matching storage reader."""
    if path.name == METADATA_FILE:
        path = path.parent
    if not path.exists():
        raise BagNotFoundError(f'{path}: no such file or directory')
    if path.is_file():
        if path.suffix == '.mcap':
            return McapFiles([path])
        if path.suffix == '.db3':
            return _RosbagsBag(path)
        raise BagFormatError(f'{path}: not a bag (expected a rosbag2 directory, an .mcap '
                             'or a .db3 file)')
    metadata_path = path / METADATA_FILE
    if not metadata_path.exists():
        files = sorted(path.glob('*.mcap'))
        if not files:
            raise BagNotFoundError(f'{path}: a directory without {METADATA_FILE} or .mcap files')
        return McapFiles(files)
    try:
        info = yaml.safe_load(metadata_path.read_text())['rosbag2_bagfile_information']
        storage, compression = info['storage_identifier'], info.get('compression_mode', '')
        files = [path / name for name in info['relative_file_paths']]
    except (yaml.YAMLError, KeyError, TypeError) as err:
        raise BagFormatError(f'{metadata_path}: not rosbag2 metadata ({err})') from None
    if storage != 'mcap' or compression:
        return _RosbagsBag(path)
    for file in files:
        if not file.exists():
            raise BagNotFoundError(f'{path}: {METADATA_FILE} lists {file.name}, which is missing')
    return McapFiles(files)


class BagReader:
    """A bag opened for reading; `messages()` can be iterated any number of times."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._storage = _open_storage(self.path)

    @functools.cached_property
    def topics(self) -> dict[str, TopicInfo]:
        """Every topic of the bag by name."""
        return self._storage.topics()

    def require_topic(self, name: str, type_name: str | None = None) -> TopicInfo:
        """The topic `name`, which must exist (and carry `type_name` if given).

        Raises `MissingTopicError` (listing the bag's topics) or `TopicTypeError`.
        """
        info = self.topics.get(name)
        if info is None and self._storage.incomplete:
            raise BagFormatError(
                f'{self.path}: damaged (it ends early or is corrupt), and its intact part '
                f'has no topic {name!r}; found: {", ".join(sorted(self.topics)) or "none"}')
        if info is None:
            raise MissingTopicError(self.path, name,
                                    {t.name: t.type_name for t in self.topics.values()})
        if type_name is not None and info.type_name != type_name:
            raise TopicTypeError(self.path, name, type_name, info.type_name)
        return info

    def messages(self, topics: Collection[str] | None = None) -> Iterator[BagMessage]:
        """Messages of `topics` (default: all) in recording order.

        Raises `BagCorruptError` after the last intact message if the data is damaged.
        """
        return self._storage.messages(set(self.topics) if topics is None else set(topics))
