"""Salvage: the messages a damaged MCAP file still holds, chunk by chunk.

The sequential reader stops at the first damaged record, so one flipped byte in a
bag's only chunk used to lose every message. Salvage walks the file's records
itself instead: a chunk that decompresses and passes its CRC gives all its messages;
a damaged one gives, message by message, what its bytes still yield (zstd decodes
block by block, so the blocks before the damage come out); a record whose framing is
broken is skipped up to the next chunk (found from the summary's chunk index where
the summary is intact, else by looking for the next chunk that verifies). Messages
taken from a chunk that failed its CRC cannot be verified one by one, so they are
counted apart (``unverified``); the pipeline still checks every frame as it checks
live input.

Schemas and channels come from the summary when it passes its CRC, and from the
records met on the way; the summary's statistics give the number of messages
recorded, hence how many were lost.
"""

from __future__ import annotations

import functools
import io
import struct
import zlib
from collections.abc import Collection, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Schema

from ngc_ros.bags.errors import BagFormatError
from ngc_ros.bags.reader import (
    BagMessage,
    BagReader,
    McapFiles,
    TopicInfo,
    channel_type_name,
    summary_is_intact,
)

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
