"""CDR bytes of ROS 2 messages written straight from numpy (every padding byte zero), and read.

A prediction's trajectory and marker array hold hundreds of nested messages
(Transform, Point, ...). Building them as rclpy objects and serialising those
costs milliseconds per message, and rclpy's serialiser leaves alignment padding
uninitialised, so equal messages can give different bytes. The adapters that
publish large messages therefore write the wire form directly with
:class:`CdrWriter`: the little-endian CDR (XCDR1) that ROS 2 calls ``cdr``,
which rclpy's ``publish`` takes as serialised bytes, rclpy's deserialiser reads
and a bag stores as it is. Equal inputs give equal bytes.

Alignment follows CDR: a primitive of size s starts at a multiple of s counted
from the end of the 4-byte encapsulation header.

:class:`CdrTemplate` is a message written once by a :class:`CdrWriter` whose stamps
and float64 coordinates are filled in per message (the node and offline replay send
one trajectory and one marker array per prediction that differ from the previous
ones only there): one copy and one array assignment instead of a call per field.

:class:`CdrReader` is the other direction for the messages read in bulk (input
PoseArrays in offline replay, predicted trajectories when bags are compared or a
Python consumer reads them): numpy views of the bytes instead of one rclpy object
per joint. It reads little- and big-endian CDR and raises
:class:`CdrFormatError` on bytes that do not hold the fields asked for.
"""

import struct

import numpy as np
from builtin_interfaces.msg import Time

from msg_adapters.stamps import duration_from_seconds

ENCAPSULATION = b'\x00\x01\x00\x00'  # CDR, little endian, no options
_BYTE_ORDERS = {b'\x00\x00': '>', b'\x00\x01': '<'}  # plain CDR, big / little endian
_UINT32 = struct.Struct('<I')
_INT32_UINT32 = struct.Struct('<iI')


class CdrWriter:
    """Appends CDR fields in declaration order; :meth:`data` returns the message bytes."""

    def __init__(self) -> None:
        self._chunks: list[bytes] = []
        self._offset = 0  # bytes written after the encapsulation header

    def put(self, data: bytes, alignment: int) -> int:
        """Append bytes already in CDR layout, padded to start at a multiple of ``alignment``.

        ``data`` is a run of fields packed by one little-endian ``struct`` (each at a
        multiple of its own size from the start) or another writer's :meth:`payload`;
        ``alignment`` is the largest alignment of the fields inside, and the first field
        must need that much, so that the run's layout is what CDR gives at this offset.
        Returns where ``data`` starts, counted from the end of the encapsulation header
        (what a :class:`CdrTemplate` needs to know of the fields it fills in later).
        """
        padding = -self._offset % alignment
        if padding:
            self._chunks.append(bytes(padding))
        self._chunks.append(data)
        start = self._offset + padding
        self._offset = start + len(data)
        return start

    def uint32(self, value: int) -> None:
        """A uint32 field, or the length of a sequence whose elements follow."""
        self.put(_UINT32.pack(value), 4)

    def boolean(self, value: bool) -> None:
        """A bool field (one byte)."""
        self.put(b'\x01' if value else b'\x00', 1)

    def string(self, text: str) -> None:
        """A string field: length with the terminating NUL, UTF-8 bytes, NUL."""
        data = text.encode() + b'\x00'
        self.put(_UINT32.pack(len(data)) + data, 4)

    def strings(self, texts: list[str] | tuple[str, ...]) -> None:
        """A string[] field."""
        self.uint32(len(texts))
        for text in texts:
            self.string(text)

    def float64s(self, values: np.ndarray) -> int:
        """Consecutive float64 fields, e.g. a Pose, or the elements of a Point[] after its length.

        Returns where the first value starts (see :meth:`put`). An empty array writes
        nothing (no element, so no alignment either) and returns the current offset.
        """
        if not values.size:
            return self._offset
        return self.put(np.ascontiguousarray(values, dtype='<f8').tobytes(), 8)

    def header(self, stamp: Time, frame_id: str) -> int:
        """A std_msgs/Header (``stamp`` from :func:`msg_adapters.stamps.stamp_from_ns`).

        Returns where its stamp starts (see :meth:`put`).
        """
        start = self.put(_INT32_UINT32.pack(stamp.sec, stamp.nanosec), 4)
        self.string(frame_id)
        return start

    def duration(self, seconds: float) -> None:
        """A builtin_interfaces/Duration, rounded to the nanosecond like the message adapters."""
        duration = duration_from_seconds(seconds)
        self.put(_INT32_UINT32.pack(duration.sec, duration.nanosec), 4)

    def payload(self) -> bytes:
        """The fields written so far, without the encapsulation header: a part to :meth:`put`."""
        return b''.join(self._chunks)

    def data(self) -> bytes:
        """The serialised message, encapsulation header included."""
        return ENCAPSULATION + self.payload()


class CdrTemplate:
    """A serialised message with slots for its stamps and float64 values, filled per message.

    The messages a publisher sends again and again (a trajectory, a marker array) differ
    only in their header stamps and their coordinates: the strings, counts, durations and
    constant fields, hence every offset and padding byte, stay the same while the frame
    id, joint names and sizes do. A template is such a message written once by a
    :class:`CdrWriter` (stamps and values zero); :meth:`fill` copies it and writes the
    stamp into every ``stamp_offsets`` and the values into the float64 fields numbered
    ``float64_slots``, with no Python object per field. The bytes are those the writer
    gives for the same stamp and values.

    Offsets count from the end of the encapsulation header, as :meth:`CdrWriter.put`
    returns them; a float64 slot ``i`` is the field at offset ``8 * i``.
    """

    def __init__(self, writer: CdrWriter, stamp_offsets: list[int],
                 float64_slots: np.ndarray) -> None:
        self._data = writer.data()
        self._stamp_offsets = [len(ENCAPSULATION) + offset for offset in stamp_offsets]
        self._slots = np.asarray(float64_slots, dtype=np.intp).reshape(-1)
        self._float64_count = (len(self._data) - len(ENCAPSULATION)) // 8

    @property
    def value_count(self) -> int:
        """How many float64 values :meth:`fill` takes."""
        return len(self._slots)

    def fill(self, stamp: Time, values: np.ndarray) -> bytes:
        """The message with ``stamp`` in every stamp field and ``values`` (any shape) in the slots.

        Raises ValueError unless ``values`` holds exactly :attr:`value_count` numbers.
        """
        flat = np.asarray(values, dtype=np.float64).reshape(-1)
        if flat.size != len(self._slots):
            raise ValueError(f'the template takes {len(self._slots)} values, got {flat.size}')
        buffer = bytearray(self._data)
        for offset in self._stamp_offsets:
            _INT32_UINT32.pack_into(buffer, offset, stamp.sec, stamp.nanosec)
        if flat.size:
            fields = np.frombuffer(buffer, dtype='<f8', count=self._float64_count,
                                   offset=len(ENCAPSULATION))
            fields[self._slots] = flat
        return bytes(buffer)


class CdrFormatError(ValueError):
    """Serialised bytes that are not the message they were read as."""


class CdrReader:
    """Reads CDR fields in declaration order from one serialised message."""

    def __init__(self, data: bytes) -> None:
        if len(data) < 4 or bytes(data[:2]) not in _BYTE_ORDERS:
            raise CdrFormatError(f'not a plain CDR message (header {bytes(data[:4])!r})')
        self._order = _BYTE_ORDERS[bytes(data[:2])]
        self._data = memoryview(data)[4:]
        self._offset = 0

    def _take(self, size: int, alignment: int) -> memoryview:
        start = self._offset + (-self._offset % alignment)
        end = start + size
        if end > len(self._data):
            raise CdrFormatError(f'message ends at byte {len(self._data)}, '
                                 f'a field needs bytes {start}..{end}')
        self._offset = end
        return self._data[start:end]

    def skip(self, size: int, alignment: int) -> None:
        """Pass over ``size`` bytes of fields aligned to ``alignment`` (nothing for 0)."""
        if size:
            self._take(size, alignment)

    def skip_sequence(self, element_size: int, alignment: int) -> None:
        """Pass over a sequence of fixed-size elements (its length, then the elements)."""
        count = self.uint32()
        if count * element_size > len(self._data):
            raise CdrFormatError(f'{count} elements of {element_size} bytes do not fit the '
                                 'message')
        self.skip(count * element_size, alignment)

    def uint32(self) -> int:
        """A uint32 field, or the length of a sequence."""
        return int.from_bytes(self._take(4, 4), 'little' if self._order == '<' else 'big')

    def int32(self) -> int:
        """An int32 field."""
        return int.from_bytes(self._take(4, 4), 'little' if self._order == '<' else 'big',
                              signed=True)

    def string(self) -> str:
        """A string field (its length counts the terminating NUL).

        Read as rclpy reads it: up to the first NUL, bytes that are not UTF-8 replaced
        (U+FFFD), a zero length as the empty string.
        """
        raw = bytes(self._take(self.uint32(), 1))
        return raw.split(b'\x00', 1)[0].decode(errors='replace')

    def strings(self) -> tuple[str, ...]:
        """A string[] field."""
        return tuple(self.string() for _ in range(self.uint32()))

    def float64s(self, count: int) -> np.ndarray:
        """``count`` consecutive float64 fields as a native float64 array (a copy)."""
        if count < 0 or count * 8 > len(self._data):
            raise CdrFormatError(f'{count} float64 values do not fit the message')
        if not count:
            return np.empty(0)
        view = self._take(8 * count, 8)
        return np.frombuffer(view, dtype=f'{self._order}f8').astype(np.float64)

    def time(self) -> tuple[int, int]:
        """A builtin_interfaces/Time as its (sec, nanosec) fields."""
        return self.int32(), self.uint32()

    def stamp_ns(self) -> int:
        """A builtin_interfaces/Time as integer nanoseconds."""
        sec, nanosec = self.time()
        return sec * 1_000_000_000 + nanosec
