"""Bag reading and writing against the real rosbags, mcap and mcap_ros2 libraries."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from bag_helpers import (
    LABEL_TOPIC,
    SKELETON_TOPIC,
    SKELETON_TYPE,
    START_NS,
    STRING_TYPE,
    skeleton_stream,
    write_stream,
)
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as RosbagsWriter
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import String

from ngc_ros.bags.errors import BagExistsError, BagFormatError, BagNotFoundError
from ngc_ros.bags.message_types import serialize
from ngc_ros.bags.reader import BagMessage, BagReader
from ngc_ros.bags.writer import BagWriter

STREAM = skeleton_stream(60)
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """A rosbag2 directory written by BagWriter from STREAM."""
    path = tmp_path_factory.mktemp('bags') / 'sample'
    with BagWriter(path) as writer:
        write_stream(writer, STREAM)
    return path


def test_rosbags_reads_what_we_write(bag):
    with RosbagsReader(bag) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in connections.items()} == {
            SKELETON_TOPIC: SKELETON_TYPE, LABEL_TOPIC: STRING_TYPE}
        assert connections[SKELETON_TOPIC].msgcount == 60
        assert connections[LABEL_TOPIC].msgcount == 6
        qos = connections[SKELETON_TOPIC].ext.offered_qos_profiles[0]
        assert qos.reliability == QosReliability.RELIABLE and qos.depth == 10
        assert reader.start_time == START_NS
        read = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
    assert read == [(topic, t, serialize(m)) for topic, t, m in STREAM]
    first = TYPESTORE.deserialize_cdr(read[0][2], SKELETON_TYPE)
    assert first.poses[3].position.y == STREAM[0][2].poses[3].position.y


def test_mcap_ros2_decodes_what_we_write(bag):
    mcap_file, = bag.glob('*.mcap')
    with mcap_file.open('rb') as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        summary = reader.get_summary()
        decoded = list(reader.iter_decoded_messages())
    assert (header.profile, header.library) == ('ros2', 'ngc_ros')
    assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
    assert [(c.topic, m.log_time) for _, c, m, _ in decoded] == [(t, s) for t, s, _ in STREAM]
    pose = decoded[2].decoded_message.poses[7].position
    expected = STREAM[2][2].poses[7].position
    assert (pose.x, pose.y, pose.z) == (expected.x, expected.y, expected.z)


def test_metadata_is_rosbag2_version_9(bag):
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['sample_0.mcap']
    assert [t['topic_metadata']['name'] for t in info['topics_with_message_count']] == sorted(
        [SKELETON_TOPIC, LABEL_TOPIC])
    assert info['message_count'] == len(STREAM)
    skeleton_meta = next(t['topic_metadata'] for t in info['topics_with_message_count']
                         if t['topic_metadata']['name'] == SKELETON_TOPIC)
    assert skeleton_meta['type_description_hash'] == TYPESTORE.hash_rihs01(SKELETON_TYPE)
    assert skeleton_meta['offered_qos_profiles'][0]['history'] == 'keep_last'


def test_our_reader_round_trip(bag):
    reader = BagReader(bag)
    assert reader.topics[SKELETON_TOPIC].message_count == 60
    assert reader.topics[SKELETON_TOPIC].offered_qos[0]['reliability'] == 'reliable'
    skeletons = list(reader.messages([SKELETON_TOPIC]))
    assert len(skeletons) == 60
    assert [serialize(m.decode()) for m in skeletons] == [
        serialize(m) for t, _, m in STREAM if t == SKELETON_TOPIC]


def test_serialisation_is_canonical_cdr():
    """Equal content gives the bytes rosbags' own serialiser (zeroed padding) gives."""
    for index in range(20):
        theirs = bytes(TYPESTORE.serialize_cdr(_rosbags_pose_array(index), SKELETON_TYPE))
        ours = serialize(BagMessage('/x', SKELETON_TYPE, 0, theirs).decode())
        assert ours == theirs


def test_writing_is_deterministic(tmp_path, bag):
    with BagWriter(tmp_path / 'sample') as writer:
        write_stream(writer, STREAM)
    for name in ('metadata.yaml', 'sample_0.mcap'):
        assert (tmp_path / 'sample' / name).read_bytes() == (bag / name).read_bytes()


def test_bare_mcap_output(tmp_path):
    path = tmp_path / 'single.mcap'
    with BagWriter(path) as writer:
        write_stream(writer, STREAM)
    assert path.is_file()
    with RosbagsReader(path) as reader:
        assert reader.message_count == len(STREAM)
    assert len(list(BagReader(path).messages())) == len(STREAM)


def _rosbags_pose_array(index: int):
    """A PoseArray built with rosbags' own message classes."""
    types = TYPESTORE.types
    pose = types['geometry_msgs/msg/Pose'](
        position=types['geometry_msgs/msg/Point'](x=float(index), y=0.5, z=-1.0),
        orientation=types['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0))
    header = types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=index, nanosec=7), frame_id='kinect')
    return types[SKELETON_TYPE](header=header, poses=[pose, pose])


@pytest.mark.parametrize(('version', 'storage'), [
    (9, StoragePlugin.MCAP), (8, StoragePlugin.MCAP), (9, StoragePlugin.SQLITE3)])
def test_reads_rosbag2_directory_written_by_rosbags(tmp_path, version, storage):
    path = tmp_path / 'from_rosbags'
    best_effort = Qos(QosHistory.KEEP_LAST, 5, QosReliability.BEST_EFFORT,
                      QosDurability.VOLATILE, QosTime(0, 0), QosTime(0, 0),
                      QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
    with RosbagsWriter(path, version=version, storage_plugin=storage) as writer:
        connection = writer.add_connection(SKELETON_TOPIC, SKELETON_TYPE, typestore=TYPESTORE,
                                           offered_qos_profiles=[best_effort])
        for i in range(5):
            writer.write(connection, 1000 + i,
                         TYPESTORE.serialize_cdr(_rosbags_pose_array(i), SKELETON_TYPE))
    reader = BagReader(path)
    info = reader.require_topic(SKELETON_TOPIC, SKELETON_TYPE)
    assert info.message_count == 5
    assert info.offered_qos[0]['reliability'] == 'best_effort'
    messages = list(reader.messages())
    assert [m.log_time_ns for m in messages] == [1000, 1001, 1002, 1003, 1004]
    decoded = messages[3].decode()
    assert decoded.header.frame_id == 'kinect' and decoded.header.stamp.sec == 3
    assert decoded.poses[1].position.x == 3.0


def test_reads_bare_mcap_written_by_mcap_ros2(tmp_path):
    path = tmp_path / 'from_mcap_ros2.mcap'
    msgdef, _ = TYPESTORE.generate_msgdef(STRING_TYPE, ros_version=2)
    with path.open('wb') as stream:
        writer = McapRos2Writer(stream)
        schema = writer.register_msgdef(STRING_TYPE, msgdef)
        for i in range(4):
            writer.write_message('/chatter', schema, {'data': f'hello {i}'}, log_time=10 + i)
        writer.finish()
    reader = BagReader(path)
    assert reader.require_topic('/chatter', STRING_TYPE).message_count == 4
    assert [m.decode().data for m in reader.messages()] == [f'hello {i}' for i in range(4)]


def _split_bag(path: Path, parts: list[list[tuple[str, str, int, object]]]) -> Path:
    """A rosbag2 directory of one MCAP file per part, as `ros2 bag record` splits one.

    Each part is [(topic, type, log time, message), ...], written in order by BagWriter;
    metadata.yaml lists the files in order and sums the counts per topic.
    """
    infos = []
    path.mkdir()
    for index, part in enumerate(parts):
        part_dir = path.parent / f'{path.name}_part_{index}'
        with BagWriter(part_dir) as writer:
            for topic, type_name, stamp, msg in part:
                writer.add_topic(topic, type_name)
                writer.write(topic, stamp, msg)
        (part_dir / f'{part_dir.name}_0.mcap').rename(path / f'{path.name}_{index}.mcap')
        info = yaml.safe_load((part_dir / 'metadata.yaml').read_text())
        infos.append(info['rosbag2_bagfile_information'])
    topics: dict[str, dict] = {}
    for info in infos:
        for entry in info['topics_with_message_count']:
            name = entry['topic_metadata']['name']
            if name in topics:
                topics[name]['message_count'] += entry['message_count']
            else:
                topics[name] = entry
    files = [{**info['files'][0], 'path': f'{path.name}_{k}.mcap'} for k, info in enumerate(infos)]
    start = infos[0]['starting_time']['nanoseconds_since_epoch']
    end = max(i['starting_time']['nanoseconds_since_epoch'] + i['duration']['nanoseconds']
              for i in infos)
    merged = {**infos[0], 'duration': {'nanoseconds': end - start},
              'message_count': sum(i['message_count'] for i in infos),
              'topics_with_message_count': list(topics.values()),
              'relative_file_paths': [f['path'] for f in files], 'files': files}
    (path / 'metadata.yaml').write_text(
        yaml.safe_dump({'rosbag2_bagfile_information': merged}, sort_keys=False))
    return path


def _stream_part(stream: list[tuple[str, int, object]]) -> list[tuple[str, str, int, object]]:
    """A `_split_bag` part holding the skeleton and label messages of `stream`."""
    types = {SKELETON_TOPIC: SKELETON_TYPE, LABEL_TOPIC: STRING_TYPE}
    return [(topic, types[topic], stamp, msg) for topic, stamp, msg in stream]


def test_topic_in_several_files_counts_the_messages_of_all(tmp_path):
    path = _split_bag(tmp_path / 'split', [_stream_part(STREAM[:40]), _stream_part(STREAM[40:])])
    with RosbagsReader(path) as reference:  # the directory is one rosbags reads, too
        assert {c.topic: c.msgcount for c in reference.connections} == {
            SKELETON_TOPIC: 60, LABEL_TOPIC: 6}
    reader = BagReader(path)
    assert {name: info.message_count for name, info in reader.topics.items()} == {
        SKELETON_TOPIC: 60, LABEL_TOPIC: 6}
    assert reader.topics[SKELETON_TOPIC].type_name == SKELETON_TYPE
    assert [(m.topic, m.log_time_ns, m.data) for m in reader.messages()] == [
        (topic, stamp, serialize(msg)) for topic, stamp, msg in STREAM]


def test_topic_whose_type_changes_between_files_is_refused(tmp_path):
    path = _split_bag(tmp_path / 'split', [
        _stream_part(STREAM[:40]),
        [(SKELETON_TOPIC, STRING_TYPE, START_NS + 10**9, String(data='not a skeleton'))]])
    with pytest.raises(BagFormatError, match=(
            f"topic '{SKELETON_TOPIC}' has type {SKELETON_TYPE} in an earlier file but "
            f'{STRING_TYPE} in split_1.mcap')):
        BagReader(path).require_topic(SKELETON_TOPIC)


def test_refuses_to_overwrite_without_asking(bag, tmp_path):
    with pytest.raises(BagExistsError, match='already exists'):
        BagWriter(bag)
    copy = tmp_path / 'copy'
    shutil.copytree(bag, copy)
    with BagWriter(copy, overwrite=True) as writer:
        writer.add_topic('/only', STRING_TYPE)
    assert set(BagReader(copy).topics) == {'/only'}
    (tmp_path / 'work').mkdir()
    (tmp_path / 'work' / 'notes.txt').write_text('precious')
    with pytest.raises(BagExistsError, match='more than a bag'):
        BagWriter(tmp_path / 'work', overwrite=True)
    assert (tmp_path / 'work' / 'notes.txt').exists()


def test_missing_bag(tmp_path):
    with pytest.raises(BagNotFoundError, match='no such file'):
        BagReader(tmp_path / 'nothing_here')
    (tmp_path / 'empty').mkdir()
    with pytest.raises(BagNotFoundError, match='without metadata.yaml'):
        BagReader(tmp_path / 'empty')
