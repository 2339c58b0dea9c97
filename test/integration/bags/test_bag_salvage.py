"""Damaged bags: small chunks keep the damage small, and salvage reads everything left.

Real MCAP files written by the package's writer, damaged on disk, read back by the
salvaging reader and by `replay --salvage`.
"""

from __future__ import annotations

import io
import struct

import pytest
from bag_helpers import REPO, run_cli, skeleton_stream, write_stream
from mcap.reader import make_reader

from ngc_ros.bags.errors import BagCorruptError, BagFormatError
from ngc_ros.bags.message_types import serialize
from ngc_ros.bags.reader import BagReader, SalvagingReader
from ngc_ros.bags.writer import BagWriter

STREAM = skeleton_stream(200)     # 6.6 s at 30 Hz, a label every 10th frame
DEMO_FILE = REPO / 'bags' / 'demo_walk' / 'demo_walk_0.mcap'


@pytest.fixture(scope='module')
def mcap_bytes(tmp_path_factory) -> bytes:
    path = tmp_path_factory.mktemp('salvage') / 'whole.mcap'
    with BagWriter(path) as writer:
        write_stream(writer, STREAM)
    return path.read_bytes()


def _chunk_indexes(data: bytes) -> list:
    return make_reader(io.BytesIO(data)).get_summary().chunk_indexes


def _flipped(tmp_path, data: bytes, at: int, name: str = 'flipped.mcap'):
    damaged = bytearray(data)
    damaged[at] ^= 0xFF
    path = tmp_path / name
    path.write_bytes(bytes(damaged))
    return path


def test_chunks_hold_about_one_second_of_messages(mcap_bytes):
    chunks = _chunk_indexes(mcap_bytes)
    assert len(chunks) == 7                               # 6.6 s of messages
    for chunk in chunks:
        assert chunk.message_end_time - chunk.message_start_time < 1_000_000_000


def test_a_flipped_byte_costs_one_chunk_and_salvage_recovers_the_rest(tmp_path, mcap_bytes):
    chunk = _chunk_indexes(mcap_bytes)[3]
    path = _flipped(tmp_path, mcap_bytes, chunk.chunk_start_offset + chunk.chunk_length // 2)
    with pytest.raises(BagCorruptError):
        list(BagReader(path).messages())
    reader = SalvagingReader(path)
    salvaged = list(reader.messages())
    report = reader.reports[0]
    assert report.recorded == len(STREAM) and report.damaged_chunks == 1
    assert report.recovered == len(salvaged) and report.lost == len(STREAM) - len(salvaged)
    in_chunk = sum(chunk.message_start_time <= t <= chunk.message_end_time
                   for _, t, _ in STREAM)
    assert len(STREAM) - in_chunk <= len(salvaged) <= len(STREAM)
    # every message outside the damaged chunk comes back exactly, in order
    original = [(topic, t, serialize(msg)) for topic, t, msg in STREAM]
    outside = [m for m in original if not chunk.message_start_time <= m[1]
               <= chunk.message_end_time]
    got = [(m.topic, m.log_time_ns, m.data) for m in salvaged
           if not chunk.message_start_time <= m.log_time_ns <= chunk.message_end_time]
    assert got == outside


def test_broken_framing_is_skipped_up_to_the_next_chunk(tmp_path, mcap_bytes):
    chunk = _chunk_indexes(mcap_bytes)[2]
    at = chunk.chunk_start_offset + 1 + 7          # the top byte of the record's length
    for name, summary in (('with_summary.mcap', True), ('without.mcap', False)):
        data = mcap_bytes if summary else mcap_bytes[:_chunk_indexes(mcap_bytes)[-1]
                                                     .chunk_start_offset
                                                     + _chunk_indexes(mcap_bytes)[-1]
                                                     .chunk_length]
        reader = SalvagingReader(_flipped(tmp_path, data, at, name))
        salvaged = list(reader.messages())
        report = reader.reports[0]
        assert report.damaged_chunks + (report.skipped_bytes > 0) >= 1
        per_chunk = len(STREAM) / len(_chunk_indexes(mcap_bytes))
        assert len(salvaged) >= len(STREAM) - 1.5 * per_chunk, report.describe()


def test_a_corrupt_summary_is_an_error_and_salvage_reads_the_data(tmp_path, mcap_bytes):
    summary_start = struct.unpack_from('<Q', mcap_bytes, len(mcap_bytes) - 37 + 9)[0]
    path = _flipped(tmp_path, mcap_bytes, mcap_bytes.index(b'reliability', summary_start))
    with pytest.raises(BagFormatError, match='corrupt summary'):
        _ = BagReader(path).topics
    reader = SalvagingReader(path)
    assert len(list(reader.messages())) == len(STREAM)
    assert reader.reports[0].recorded is None       # the summary's count is not believed


def test_replay_salvage_of_the_demo_bag_with_a_flipped_byte(tmp_path):
    """The demo bag's 223 frames were all lost to one flipped byte; now one chunk at most."""
    data = DEMO_FILE.read_bytes()
    chunks = _chunk_indexes(data)
    assert len(chunks) >= 8                        # 8.3 s of frames, ~1 s per chunk
    middle = chunks[len(chunks) // 2]
    bag = _flipped(tmp_path, data, middle.chunk_start_offset + middle.chunk_length // 2,
                   'demo_flipped.mcap')
    plain = run_cli('replay', bag, '--output', tmp_path / 'plain', '--no-progress')
    assert plain.returncode == 4 and '--salvage' in plain.stderr
    result = run_cli('replay', bag, '--output', tmp_path / 'salvaged', '--no-progress',
                     '--salvage', timeout=300)
    assert result.returncode == 0, result.stderr
    line = next(s for s in result.stderr.splitlines() if 'salvaged' in s)
    recovered = int(line.split('salvaged ')[1].split()[0])
    assert f'of {2 * 223} messages' in line                 # frames + ground-truth labels
    assert 2 * 223 - recovered <= 2 * 40                    # at most about one chunk lost
    frames = sum(1 for _ in BagReader(tmp_path / 'salvaged').messages(['/human/action']))
    assert frames > 150
