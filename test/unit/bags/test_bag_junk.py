"""Bags that are no bags (issue 28): only regular files are opened, so a FIFO, a device or
a directory named like a file is refused at once, naming what it is; and a file that
turns into zeros stops being read at the first zero record, whatever the file's size.

A refusal that did not come would block (a FIFO) or read forever (/dev/zero), so each
attempt runs in a thread the test waits for a bounded time: it fails, it does not hang.
"""
from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest
from bag_helpers import REPO

from ngc_ros.bags.errors import BagCorruptError, BagError, BagFormatError
from ngc_ros.bags.reader import BagReader

DEMO = REPO / 'bags' / 'demo_walk'
MCAP_MAGIC = b'\x89MCAP0\r\n'
WAIT_S = 20.0


def failure_of(read, wait_s: float = WAIT_S) -> BagError:
    """The BagError ``read()`` raises, within ``wait_s`` (a test failure otherwise)."""
    caught: list[BaseException] = []

    def attempt() -> None:
        try:
            read()
        except BaseException as error:  # noqa: BLE001 - handed to the test
            caught.append(error)

    thread = threading.Thread(target=attempt, daemon=True)
    thread.start()
    thread.join(wait_s)
    assert not thread.is_alive(), f'still reading after {wait_s} s'
    assert caught and isinstance(caught[0], BagError), caught
    return caught[0]


def opened(path: Path):
    """Open ``path`` as a bag and read its topics and messages."""
    return lambda: list(BagReader(path).messages())


def fifo(path: Path) -> Path:
    os.mkfifo(path)
    return path


@pytest.mark.parametrize(('make', 'needle'), [
    (lambda tmp: fifo(tmp / 'bag.mcap'), 'a FIFO, not a bag'),
    (lambda tmp: Path('/dev/zero'), 'a character device, not a bag'),
    (lambda tmp: fifo(tmp / 'plain_fifo'), 'a FIFO, not a bag'),
])
def test_a_path_that_is_no_regular_file_is_refused_at_once(tmp_path, make, needle):
    path = make(tmp_path)
    error = failure_of(opened(path))
    assert isinstance(error, BagFormatError) and str(error) == (
        f'{path}: {needle} (a bag is a rosbag2 directory or a regular .mcap or .db3 file)')


def test_a_fifo_or_a_directory_named_like_a_data_file_in_a_bag_directory(tmp_path):
    fifo(tmp_path / 'x.mcap')
    assert str(failure_of(opened(tmp_path))) == (
        f'{tmp_path}: x.mcap is a FIFO, not a regular file')
    other = tmp_path / 'other'
    (other / 'y.mcap').mkdir(parents=True)
    assert str(failure_of(opened(other))) == (
        f'{other}: y.mcap is a directory, not a regular file')


def test_metadata_beside_a_fifo_data_file(tmp_path):
    bag = tmp_path / 'bag'
    bag.mkdir()
    metadata = (DEMO / 'metadata.yaml').read_text()
    (bag / 'metadata.yaml').write_text(metadata)
    data_name = next(p.name for p in DEMO.iterdir() if p.suffix == '.mcap')
    fifo(bag / data_name)
    assert str(failure_of(opened(bag))) == f'{bag}: {data_name} is a FIFO, not a regular file'
    fifo(tmp_path / 'metadata_fifo')
    (tmp_path / 'meta_bag').mkdir()
    os.rename(tmp_path / 'metadata_fifo', tmp_path / 'meta_bag' / 'metadata.yaml')
    assert str(failure_of(opened(tmp_path / 'meta_bag'))) == (
        f'{tmp_path / "meta_bag"}: metadata.yaml is a FIFO, not a regular file')


def zero_filled(path: Path, head: bytes, zeros: int) -> Path:
    """``head`` then ``zeros`` zero bytes (written sparsely: no 50 MB of disk)."""
    with path.open('wb') as file:
        file.write(head)
        file.truncate(len(head) + zeros)
    return path


def test_mcap_magic_then_zeros_is_rejected_at_the_first_record(tmp_path):
    """50 MB of zeros after the magic: rejected at byte 8 + one record header, in a time
    that does not grow with the file (before: 29.5 s, every zero read)."""
    path = zero_filled(tmp_path / 'zeros.mcap', MCAP_MAGIC, 50 * 2**20)
    started = time.monotonic()
    error = failure_of(opened(path))
    assert isinstance(error, BagCorruptError), error
    assert error.offset < 4096 and error.messages_read == 0, str(error)
    assert 'reserved opcode 0x00' in str(error)
    assert time.monotonic() - started < 10.0


def test_a_bag_that_ends_in_zeros_keeps_its_messages_and_stops_there(tmp_path):
    """A recording whose tail was preallocated and never written: every message before
    the zeros is delivered, reading stops at the first zero record."""
    demo = next(p for p in DEMO.iterdir() if p.suffix == '.mcap')
    data = demo.read_bytes()
    cut = len(data) // 2
    path = zero_filled(tmp_path / 'tail.mcap', data[:cut], 50 * 2**20)
    messages: list = []
    error = failure_of(lambda: messages.extend(BagReader(path).messages()))
    assert isinstance(error, BagCorruptError), error
    assert error.messages_read > 0 and len(messages) > 0
    assert error.offset <= cut + 2**16, str(error)
