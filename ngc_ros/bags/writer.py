"""Write rosbag2-compatible MCAP bags that `ros2 bag`, Foxglove and the `mcap` CLI accept.

A bag is a directory holding `metadata.yaml` (rosbag2 format version 9, as ROS 2 Jazzy
writes it) and one chunked, zstd-compressed, indexed MCAP file with the `ros2` profile,
`ros2msg` schemas, CDR payloads and each topic's offered QoS profiles; a path ending in
`.mcap` gives that file alone. Writing is deterministic: nothing depends on the wall
clock or the host, so the same messages give byte-identical bags.

Chunks are small: one holds the messages of about `chunk_duration_s` (1 s) of log time
(or `chunk_bytes`, whichever comes first), so that a damaged chunk costs that much and
no more (`reader.SalvagingReader` reads the rest), and a crash loses at most the chunk in
progress: the file is flushed after every message, and `close()` (also run on leaving a
`with` block by an exception) writes the index and the metadata that make the bag
complete. A file the system refuses to create or write (no permission, no space) is a
`FileAccessError` naming it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml
from mcap.writer import CompressionType, Writer

from ngc_ros.bags.errors import BagExistsError, FileAccessError
from ngc_ros.bags.message_types import (
    MESSAGE_ENCODING,
    SCHEMA_ENCODING,
    schema_of,
    serialize,
)
from ngc_ros.bags.qos import DEFAULT_OFFERED_QOS, OfferedQos
from ngc_ros.bags.reader import METADATA_FILE

LIBRARY = 'ngc_ros'
ROSBAG2_VERSION = 9
ROS_DISTRO = 'jazzy'
DEFAULT_CHUNK_BYTES = 1 << 20
DEFAULT_CHUNK_S = 1.0


class _PlainDumper(getattr(yaml, 'CSafeDumper', yaml.SafeDumper)):
    """YAML without anchors and aliases: rosbag2 metadata repeats equal QoS blocks verbatim.

    libyaml's emitter where PyYAML has it (5x faster than the pure-Python one, the same
    text: the bundled bags regenerate byte for byte with either, test_bag_bundled).
    """

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _dump_yaml(data: Any) -> str:
    return yaml.dump(data, Dumper=_PlainDumper, sort_keys=False)


class _Topic:
    """A registered topic: its MCAP channel and what metadata.yaml says about it."""

    def __init__(self, name: str, type_name: str, type_hash: str, channel_id: int,
                 offered_qos: Sequence[OfferedQos]) -> None:
        self.name = name
        self.type_name = type_name
        self.type_hash = type_hash
        self.channel_id = channel_id
        self.offered_qos = [dict(p) for p in offered_qos]
        self.count = 0

    def metadata(self) -> dict[str, Any]:
        return {
            'topic_metadata': {
                'name': self.name,
                'type': self.type_name,
                'serialization_format': MESSAGE_ENCODING,
                'offered_qos_profiles': self.offered_qos,
                'type_description_hash': self.type_hash,
            },
            'message_count': self.count,
        }


def _prepare_output(path: Path, overwrite: bool) -> None:
    """Make room for a new bag at `path`, deleting an old bag only when asked to."""
    try:
        _make_room(path, overwrite)
    except OSError as err:
        raise FileAccessError.of(err, path, 'create') from None


def _make_room(path: Path, overwrite: bool) -> None:
    """`_prepare_output` without turning the system's refusals into `FileAccessError`."""
    if path.exists():
        if not overwrite:
            raise BagExistsError(f'{path} already exists (pass --overwrite to replace it)')
        if path.is_file():
            path.unlink()
        else:
            entries = list(path.iterdir())
            if any(e.is_dir() or (e.name != METADATA_FILE and e.suffix != '.mcap')
                   for e in entries):
                raise BagExistsError(f'{path} exists and holds more than a bag; not deleting it')
            for entry in entries:
                entry.unlink()
            path.rmdir()
    path.parent.mkdir(parents=True, exist_ok=True)


class BagWriter:
    """A bag being written; use as a context manager or call `close()`."""

    def __init__(self, path: str | Path, *, overwrite: bool = False,
                 chunk_bytes: int = DEFAULT_CHUNK_BYTES,
                 chunk_duration_s: float = DEFAULT_CHUNK_S,
                 custom_data: Mapping[str, str] | None = None) -> None:
        self.path = Path(path)
        _prepare_output(self.path, overwrite)
        self._mcap_path = (self.path if self.path.suffix == '.mcap'
                           else self.path / f'{self.path.name}_0.mcap')
        self._custom_data = dict(custom_data or {})
        try:
            if self._mcap_path != self.path:
                self.path.mkdir()
            self._stream = self._mcap_path.open('wb')
        except OSError as err:
            raise FileAccessError.of(err, self.path, 'create') from None
        self._mcap = Writer(self._stream, chunk_size=chunk_bytes,
                            compression=CompressionType.ZSTD, enable_data_crcs=True)
        self._chunk_ns = int(chunk_duration_s * 1e9)
        self._chunk_start_ns: int | None = None  # log time of the open chunk's first message
        self._closed = False
        self._guarded(lambda: self._mcap.start(profile='ros2', library=LIBRARY))
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._first_ns: int | None = None
        self._last_ns = 0

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(topic.count for topic in self._topics.values())

    def add_topic(self, name: str, type_name: str,
                  offered_qos: Sequence[OfferedQos] = (DEFAULT_OFFERED_QOS,)) -> None:
        """Register a topic before writing to it; registering it again is a no-op."""
        if name in self._topics:
            return
        msgdef, type_hash = schema_of(type_name)
        if type_name not in self._schemas:
            self._schemas[type_name] = self._mcap.register_schema(
                type_name, SCHEMA_ENCODING, msgdef.encode())
        qos_text = _dump_yaml([dict(p) for p in offered_qos]).strip()
        channel_id = self._mcap.register_channel(
            name, MESSAGE_ENCODING, self._schemas[type_name],
            {'offered_qos_profiles': qos_text, 'topic_type_hash': type_hash})
        self._topics[name] = _Topic(name, type_name, type_hash, channel_id, offered_qos)

    def write(self, topic: str, log_time_ns: int, message: Any) -> None:
        """Append `message` (an rclpy message, or its CDR bytes) logged at `log_time_ns`."""
        entry = self._topics[topic]
        data = message if isinstance(message, bytes) else serialize(message)
        if (self._chunk_start_ns is not None
                and log_time_ns - self._chunk_start_ns >= self._chunk_ns):
            self._guarded(self._mcap.flush)  # ends the open chunk
            self._chunk_start_ns = None
        self._guarded(lambda: self._mcap.add_message(
            entry.channel_id, log_time=log_time_ns, data=data, publish_time=log_time_ns))
        self._guarded(self._stream.flush)
        if self._chunk_start_ns is None:
            self._chunk_start_ns = log_time_ns
        entry.count += 1
        self._first_ns = log_time_ns if self._first_ns is None else min(self._first_ns,
                                                                         log_time_ns)
        self._last_ns = max(self._last_ns, log_time_ns)

    def _metadata(self) -> dict[str, Any]:
        start = self._first_ns or 0
        duration = self._last_ns - start if self._first_ns is not None else 0
        count = self.message_count
        return {
            'version': ROSBAG2_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [self._topics[name].metadata()
                                          for name in sorted(self._topics)],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._mcap_path.name],
            'files': [{
                'path': self._mcap_path.name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration},
                'message_count': count,
            }],
            'custom_data': self._custom_data,
            'ros_distro': ROS_DISTRO,
        }

    def close(self) -> None:
        """Write the MCAP summary and `metadata.yaml`; safe to call more than once."""
        if self._closed:
            return
        metadata = self._metadata()
        self._guarded(lambda: self._finish(metadata))
        self._closed = True

    def _finish(self, metadata: dict[str, Any]) -> None:
        """Write the summary, close the file, write `metadata.yaml`."""
        self._mcap.add_metadata('rosbag2', {
            'serialized_metadata': _dump_yaml(metadata)})
        self._mcap.finish()
        self._stream.close()
        if self._mcap_path != self.path:
            (self.path / METADATA_FILE).write_text(
                _dump_yaml({'rosbag2_bagfile_information': metadata}))

    def _guarded(self, step: Callable[[], object]) -> None:
        """Run a step that writes; the system refusing it ends the bag as a `FileAccessError`.

        What reached the file stays there (readable up to the last whole chunk); the
        bag is closed without its summary, and `close()` does nothing more.
        """
        try:
            step()
        except OSError as err:
            self._closed = True
            try:
                self._stream.close()
            except OSError:
                pass  # the same refusal again, flushing what could not be written
            raise FileAccessError.of(err, self._mcap_path, 'write') from None
