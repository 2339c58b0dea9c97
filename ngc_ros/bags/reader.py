"""Read ROS 2 bags: rosbag2 directories (MCAP or SQLite storage) and bare `.mcap` files,
and salvage what a damaged MCAP file still holds.

`BagReader`: MCAP data is read sequentially with the `mcap` library's stream reader, so a
bag whose end is missing (a recorder that was killed, a copy cut short) still yields every
message before the damage; the iterator then raises `BagCorruptError`, which says how far
it got. SQLite and compressed rosbag2 bags are read through `rosbags`. Payloads stay CDR
bytes until `BagMessage.decode` turns them into the rclpy message the node would receive.

`SalvagingReader`: the sequential reader stops at the first damaged record, so one flipped
byte in a bag's only chunk would lose every message. Salvage walks the file's records
itself instead: a chunk that decompresses and passes its CRC gives all its messages; a
damaged one gives, message by message, what its bytes still yield (zstd decodes block by
block, so the blocks before the damage come out); a record whose framing is broken is
skipped up to the next chunk (found from the summary's chunk index where the summary is
intact, else by looking for the next chunk that verifies). Messages taken from a chunk
that failed its CRC cannot be verified one by one, so they are counted apart
(``unverified``); the pipeline still checks every frame as it checks live input. Schemas
and channels come from the summary when it passes its CRC, and from the records met on
the way; the summary's statistics give the number of messages recorded, hence how many
were lost.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import stat
import struct
import zlib
from collections.abc import Collection, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO, Protocol

import yaml
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Schema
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
from ngc_ros.data.file_kinds import file_kind

METADATA_FILE = 'metadata.yaml'

# What the mcap parsers raise on bytes that end early or do not parse.
#: MCAP's reserved opcode: no record has it (a run of zero bytes reads as such records).
_RESERVED_OPCODE = 0x00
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
                records = _StrictStreamReader(stream, validate_crcs=True).records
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


class _StrictStreamReader(StreamReader):
    """The `mcap` stream reader, stopping at the first record no MCAP writer makes.

    The library skips records of unknown opcode, as the format allows for forward
    compatibility, so a zero-filled stretch (a preallocated file whose recorder died)
    reads as millions of empty records of opcode 0x00 and takes time in proportion to the
    file's size. But 0x00 is reserved and never written, and the first record after the
    magic must be the Header, so either is damage: reading stops there, in time in
    proportion to what was read before it.
    """

    def _read_record(self, opcode: int, length: int) -> Any:
        started = getattr(self, '_header_read', False)
        if opcode == _RESERVED_OPCODE or not (started or opcode == Opcode.HEADER):
            what = 'the reserved opcode 0x00' if opcode == _RESERVED_OPCODE else \
                f'opcode {opcode:#04x} where the Header record must come first'
            raise McapError(f'not an MCAP record: {what}')
        self._header_read = True
        return super()._read_record(opcode, length)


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
        for record in _StrictStreamReader(stream).records:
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
    """Work out what kind of bag `path` is and return the matching storage reader.

    Only regular files are opened, and a directory only looked into: a FIFO would block
    the reader until something writes to it, a device (``/dev/zero``) be read forever,
    so each is refused at once, naming what it is.
    """
    if path.name == METADATA_FILE:
        path = path.parent
    mode = _mode(path)
    if mode is None:
        raise BagNotFoundError(f'{path}: no such file or directory')
    if stat.S_ISREG(mode):
        if path.suffix == '.mcap':
            return McapFiles([path])
        if path.suffix == '.db3':
            return _RosbagsBag(path)
        raise BagFormatError(f'{path}: not a bag (expected a rosbag2 directory, an .mcap '
                             'or a .db3 file)')
    if not stat.S_ISDIR(mode):
        raise BagFormatError(f'{path}: {file_kind(mode)}, not a bag (a bag is a rosbag2 '
                             'directory or a regular .mcap or .db3 file)')
    metadata_path = path / METADATA_FILE
    if _mode(metadata_path) is None:
        files = sorted(path.glob('*.mcap'))
        if not files:
            raise BagNotFoundError(f'{path}: a directory without {METADATA_FILE} or .mcap files')
        return McapFiles([_regular(file, path) for file in files])
    _regular(metadata_path, path)
    try:
        info = yaml.safe_load(metadata_path.read_text())['rosbag2_bagfile_information']
        storage, compression = info['storage_identifier'], info.get('compression_mode', '')
        files = [path / name for name in info['relative_file_paths']]
    except (yaml.YAMLError, KeyError, TypeError) as err:
        raise BagFormatError(f'{metadata_path}: not rosbag2 metadata ({err})') from None
    for file in files:
        if _mode(file) is None:
            raise BagNotFoundError(f'{path}: {METADATA_FILE} lists {file.name}, which is missing')
        _regular(file, path)
    if storage != 'mcap' or compression:
        return _RosbagsBag(path)
    return McapFiles(files)


def _mode(path: Path) -> int | None:
    """``st_mode`` of ``path`` (links followed), None where there is nothing."""
    try:
        return path.stat().st_mode
    except FileNotFoundError:
        return None


def _regular(file: Path, bag: Path) -> Path:
    """``file`` of the bag directory ``bag`` if it is a regular file, else BagFormatError."""
    mode = file.stat().st_mode
    if not stat.S_ISREG(mode):
        raise BagFormatError(f'{bag}: {file.name} is {file_kind(mode)}, not a regular file')
    return file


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


MAGIC = b'\x89MCAP0\r\n'
_HEAD = struct.Struct('<BQ')               # opcode, record length
_MESSAGE = struct.Struct('<HIQQ')           # channel id, sequence, log time, publish time
_KNOWN = frozenset(int(opcode) for opcode in Opcode)
_ZSTD_PIECE = 4096                          # compressed bytes fed per decompression call


@dataclass
class SalvageReport:
    """What a salvage read of one file recovered and lost."""

    path: Path
    recovered: int = 0          # messages delivered (of any topic)
    unverified: int = 0         # of them, from chunks that failed their CRC
    damaged_chunks: int = 0
    skipped_bytes: int = 0      # bytes of broken framing stepped over
    recorded: int | None = None  # messages the intact summary counts; None if unknown

    @property
    def lost(self) -> int | None:
        """Messages recorded but not recovered (None when the count recorded is unknown)."""
        return None if self.recorded is None else max(self.recorded - self.recovered, 0)

    def describe(self) -> str:
        """One line for the user."""
        lost = 'an unknown number' if self.lost is None else str(self.lost)
        of = '' if self.recorded is None else f' of {self.recorded}'
        return (f'{self.path}: salvaged {self.recovered}{of} messages ({self.unverified} of '
                f'them from {self.damaged_chunks} damaged chunks, unverified); {lost} lost')


@dataclass
class _Index:
    """What the intact summary says: schemas, channels, chunk offsets, message count."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    chunk_starts: list[int] = field(default_factory=list)
    recorded: int | None = None


def _summary_index(data: bytes) -> _Index:
    """The summary's index, or an empty one if the file has no intact summary."""
    stream = io.BytesIO(data)
    try:
        summary = make_reader(stream).get_summary()
        if summary is None or not summary_is_intact(stream):
            return _Index()
    except Exception:  # noqa: BLE001 - a damaged summary is only less help
        return _Index()
    recorded = summary.statistics.message_count if summary.statistics is not None else None
    return _Index(dict(summary.schemas), dict(summary.channels),
                  sorted(c.chunk_start_offset for c in summary.chunk_indexes), recorded)


def _decompressed(chunk: Chunk) -> tuple[bytes, bool]:
    """The chunk's records as far as they decompress, and whether all passed the CRC."""
    if chunk.compression == '':
        data = chunk.data
    elif chunk.compression == 'zstd':
        pieces = []
        decompressor = zstandard.ZstdDecompressor().decompressobj()
        try:
            for start in range(0, len(chunk.data), _ZSTD_PIECE):
                pieces.append(decompressor.decompress(chunk.data[start:start + _ZSTD_PIECE]))
        except zstandard.ZstdError:
            pass  # keep the blocks decoded before the damage
        data = b''.join(pieces)
    else:
        return b'', False
    intact = (len(data) == chunk.uncompressed_size
              and (chunk.uncompressed_crc == 0 or zlib.crc32(data) == chunk.uncompressed_crc))
    return data, intact


def _read_chunk(body: bytes) -> Chunk | None:
    """The chunk record in ``body`` (the record's content), None if it does not parse."""
    try:
        return Chunk.read(ReadDataStream(io.BytesIO(body)))
    except Exception:  # noqa: BLE001 - damaged fields fail in many ways
        return None


def _records(data: bytes) -> Iterator[tuple[int, bytes]]:
    """(opcode, content) of the records in ``data``, up to the first that is cut short."""
    pos = 0
    while pos + _HEAD.size <= len(data):
        opcode, length = _HEAD.unpack_from(data, pos)
        end = pos + _HEAD.size + length
        if opcode not in _KNOWN or end > len(data):
            return
        yield opcode, data[pos + _HEAD.size:end]
        pos = end


class _Salvager:
    """One pass over a file's bytes, yielding messages and filling the report."""

    def __init__(self, path: Path, topics: Collection[str], report: SalvageReport) -> None:
        self.data = path.read_bytes()
        self.topics = topics
        self.report = report
        index = _summary_index(self.data)
        self.schemas, self.channels = index.schemas, index.channels
        self.chunk_starts = index.chunk_starts
        report.recorded = index.recorded

    def messages(self) -> Iterator[BagMessage]:
        """The file's messages of the selected topics, record by record, in file order."""
        data = self.data
        pos = len(MAGIC) if data.startswith(MAGIC) else 0
        while pos + _HEAD.size <= len(data):
            opcode, length = _HEAD.unpack_from(data, pos)
            end = pos + _HEAD.size + length
            if opcode in (Opcode.DATA_END, Opcode.FOOTER):
                return
            if opcode not in _KNOWN or end > len(data):
                pos = self._resync(pos + 1)
                continue
            body = data[pos + _HEAD.size:end]
            if opcode == Opcode.CHUNK:
                chunk = _read_chunk(body)
                records, intact = _decompressed(chunk) if chunk else (b'', False)
                if not intact:
                    self.report.damaged_chunks += 1
                yield from self._from_records(_records(records), verified=intact)
                if not intact and not self._plausible_record_at(end):
                    pos = self._resync(pos + 1)
                    continue
            else:
                yield from self._from_records([(opcode, body)], verified=True)
            pos = end

    def _plausible_record_at(self, pos: int) -> bool:
        """Whether a record (or the end of the file) starts at ``pos``."""
        if pos + _HEAD.size > len(self.data):
            return pos <= len(self.data)
        opcode, length = _HEAD.unpack_from(self.data, pos)
        return opcode in _KNOWN and pos + _HEAD.size + length <= len(self.data)

    def _resync(self, pos: int) -> int:
        """Where the next chunk at or after ``pos`` starts (the file's end if none)."""
        following = [start for start in self.chunk_starts if start >= pos]
        found = following[0] if following else self._scan_for_chunk(pos)
        self.report.skipped_bytes += found - pos + 1
        return found

    def _scan_for_chunk(self, pos: int) -> int:
        """The next offset holding a chunk record that decompresses and verifies."""
        data = self.data
        while (pos := data.find(bytes([Opcode.CHUNK]), pos)) != -1:
            if self._plausible_record_at(pos):
                _, length = _HEAD.unpack_from(data, pos)
                chunk = _read_chunk(data[pos + _HEAD.size:pos + _HEAD.size + length])
                if chunk is not None and _decompressed(chunk)[1]:
                    return pos
            pos += 1
        return len(data)

    def _from_records(self, records: Iterable[tuple[int, bytes]],
                      verified: bool) -> Iterator[BagMessage]:
        """Messages of the selected topics among ``records``; schemas and channels noted."""
        for opcode, body in records:
            try:
                if opcode == Opcode.SCHEMA:
                    schema = Schema.read(ReadDataStream(io.BytesIO(body)))
                    self.schemas.setdefault(schema.id, schema)
                elif opcode == Opcode.CHANNEL:
                    channel = Channel.read(ReadDataStream(io.BytesIO(body)))
                    self.channels.setdefault(channel.id, channel)
                elif opcode == Opcode.MESSAGE:
                    channel_id, _, log_time, _ = _MESSAGE.unpack_from(body)
                    channel = self.channels.get(channel_id)
                    if channel is None:
                        continue  # its channel was lost: the message cannot be placed
                    self.report.recovered += 1
                    self.report.unverified += not verified
                    if channel.topic in self.topics:
                        yield BagMessage(channel.topic, channel_type_name(channel, self.schemas),
                                         log_time, body[_MESSAGE.size:])
            except Exception:  # noqa: BLE001 - a damaged record: the rest is no better
                return


class SalvagingReader(BagReader):
    """A `BagReader` that salvages damaged MCAP files instead of stopping at the damage.

    ``reports`` holds one `SalvageReport` per file of the latest ``messages()`` pass.
    Bags in other storage (SQLite, compressed rosbag2) are read as `BagReader` reads them.
    """

    def __init__(self, path: str | Path) -> None:
        super().__init__(path)
        self.reports: list[SalvageReport] = []

    @functools.cached_property
    def topics(self) -> dict[str, TopicInfo]:
        """The bag's topics, from the intact summary, else from the salvaged records."""
        try:
            return self._storage.topics()
        except BagFormatError:
            if not isinstance(self._storage, McapFiles):
                raise
        found: dict[str, TopicInfo] = {}
        for path in self._storage.files:
            salvager = _Salvager(path, (), SalvageReport(path))
            for _ in salvager.messages():
                pass  # the pass notes every schema and channel
            for channel in salvager.channels.values():
                found.setdefault(channel.topic, TopicInfo(
                    channel.topic, channel_type_name(channel, salvager.schemas), None))
        return found

    def messages(self, topics: Collection[str] | None = None) -> Iterator[BagMessage]:
        """Messages of ``topics`` (default: all) that the files still hold, in file order."""
        if not isinstance(self._storage, McapFiles):
            return super().messages(topics)
        self.reports = [SalvageReport(path) for path in self._storage.files]
        wanted = set(self.topics) if topics is None else set(topics)
        return (message for report in self.reports
                for message in _Salvager(report.path, wanted, report).messages())
