"""Damaged and unsuitable bags: clear errors, and every intact message still delivered."""

from __future__ import annotations

import pytest
from bag_helpers import (
    LABEL_TOPIC,
    SKELETON_TOPIC,
    SKELETON_TYPE,
    STRING_TYPE,
    skeleton_stream,
    write_stream,
)

from ngc_ros.bags.errors import (
    BagCorruptError,
    BagFormatError,
    MissingTopicError,
    TopicTypeError,
)
from ngc_ros.bags.message_types import serialize
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter

STREAM = skeleton_stream(200)
SMALL_CHUNKS = 16 * 1024


@pytest.fixture(scope='module')
def mcap_bytes(tmp_path_factory):
    """An MCAP file of STREAM in many small chunks, as bytes."""
    path = tmp_path_factory.mktemp('damage') / 'whole.mcap'
    with BagWriter(path, chunk_bytes=SMALL_CHUNKS) as writer:
        write_stream(writer, STREAM)
    return path.read_bytes()


def _read_until_damage(path):
    """Messages delivered before the reader raised, and the error it raised."""
    delivered = []
    with pytest.raises(BagCorruptError) as raised:
        delivered.extend(BagReader(path).messages())
    return delivered, raised.value


@pytest.mark.parametrize('fraction', [0.3, 0.75, 0.999])
def test_truncated_file_keeps_every_intact_message(tmp_path, mcap_bytes, fraction):
    path = tmp_path / 'cut.mcap'
    path.write_bytes(mcap_bytes[:int(len(mcap_bytes) * fraction)])
    delivered, error = _read_until_damage(path)
    assert error.truncated and 'truncated' in str(error)
    assert error.messages_read == len(delivered) > 0
    assert f'{len(delivered)} messages' in str(error)
    # Everything delivered is exactly the recorded prefix, so it can be used.
    assert [serialize(m.decode()) for m in delivered] == [
        serialize(msg) for _, _, msg in STREAM[:len(delivered)]]
    if fraction > 0.99:  # only the index was cut off: no message is lost
        assert len(delivered) == len(STREAM)


def test_flipped_byte_is_reported_as_corrupt(tmp_path, mcap_bytes):
    damaged = bytearray(mcap_bytes)
    damaged[len(damaged) // 2] ^= 0xFF
    path = tmp_path / 'flipped.mcap'
    path.write_bytes(bytes(damaged))
    delivered, error = _read_until_damage(path)
    assert not error.truncated and 'corrupt' in str(error)
    assert 0 < len(delivered) < len(STREAM)
    assert error.offset <= len(mcap_bytes) // 2 + SMALL_CHUNKS


def test_recording_killed_before_metadata_is_still_readable(tmp_path, mcap_bytes):
    bag = tmp_path / 'killed'
    bag.mkdir()
    (bag / 'killed_0.mcap').write_bytes(mcap_bytes[:len(mcap_bytes) // 2])
    reader = BagReader(bag)
    assert reader.topics[SKELETON_TOPIC].message_count is None  # no index to count with
    delivered, error = _read_until_damage(bag)
    assert error.truncated and len(delivered) > 0


def test_topic_lost_to_damage_is_not_called_missing(tmp_path, mcap_bytes):
    path = tmp_path / 'stub.mcap'
    path.write_bytes(mcap_bytes[:100])  # the header, and not even one whole chunk
    with pytest.raises(BagFormatError, match='damaged .* has no topic'):
        BagReader(path).require_topic(SKELETON_TOPIC, SKELETON_TYPE)


def test_not_an_mcap_file(tmp_path):
    path = tmp_path / 'notes.mcap'
    path.write_text('these are not the bytes you are looking for')
    _, error = _read_until_damage(path)
    assert 'magic' in str(error) and error.messages_read == 0
    other = tmp_path / 'notes.txt'
    other.write_text('hello')
    with pytest.raises(BagFormatError, match='not a bag'):
        BagReader(other)


def test_bad_metadata_yaml(tmp_path):
    (tmp_path / 'metadata.yaml').write_text('just: [a, list')
    with pytest.raises(BagFormatError, match='not rosbag2 metadata'):
        BagReader(tmp_path)


def test_missing_topic_lists_what_the_bag_has(tmp_path):
    path = tmp_path / 'labels_only'
    with BagWriter(path) as writer:
        writer.add_topic(LABEL_TOPIC, STRING_TYPE)
        writer.add_topic('/tf_like', 'geometry_msgs/msg/PoseStamped')
    with pytest.raises(MissingTopicError) as raised:
        BagReader(path).require_topic(SKELETON_TOPIC, SKELETON_TYPE)
    text = str(raised.value)
    assert f"no topic '{SKELETON_TOPIC}'" in text
    assert f'{LABEL_TOPIC}  [{STRING_TYPE}]' in text
    assert '/tf_like  [geometry_msgs/msg/PoseStamped]' in text


def test_topic_of_the_wrong_type(tmp_path):
    path = tmp_path / 'strings'
    with BagWriter(path) as writer:
        writer.add_topic(SKELETON_TOPIC, STRING_TYPE)
    with pytest.raises(TopicTypeError, match=f'has type {STRING_TYPE}, expected {SKELETON_TYPE}'):
        BagReader(path).require_topic(SKELETON_TOPIC, SKELETON_TYPE)
