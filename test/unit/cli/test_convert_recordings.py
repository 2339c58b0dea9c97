"""`convert` of real body-tracker recordings: their own stamps, frame and layout in the bag."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from bag_helpers import SKELETON_TOPIC
from sensor_files import azure_line, write_azure_csv, write_kinect_v2_csv

from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.dataset_bags import DEFAULT_START_NS
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.convert import main as convert
from ngc_ros.data.k4abt import K4ABT_JOINT_NAMES
from ngc_ros.data.layouts import get_layout

#: 100 ns ticks: jittered 33 ms steps and one lost frame (67 ms), as the Kinect v2 files.
TICKS = [31867373716, 31867714416, 31868043803, 31868373811, 31869043600, 31869373802]
NTU = get_layout('ntu-25').joint_names


def _kinect_file(tmp_path):
    rng = np.random.default_rng(0)
    # Six decimals, as the real files: the file holds these values exactly.
    positions = np.round(rng.uniform(-1.0, 1.0, (len(TICKS), 25, 3)) + [0.0, 0.0, 2.5], 6)
    states = np.full((len(TICKS), 25), 2)
    states[1, 7] = 1
    return write_kinect_v2_csv(tmp_path / 'Ges09_test.csv', TICKS, positions, states), positions


def _frames(bag):
    frames = [joints_from_pose_array(m.decode()) for m in BagReader(bag).messages([SKELETON_TOPIC])]
    return np.array([f.stamp_ns for f in frames]), np.stack([f.joints for f in frames])


def _custom_data(bag):
    return yaml.safe_load((bag / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['custom_data']


def test_kinect_v2_bag_keeps_the_recorded_stamps_and_camera_frame(tmp_path, capsys):
    path, positions = _kinect_file(tmp_path)
    bag = tmp_path / 'ges09'
    assert convert([str(path), '--format', 'kinect-v2-csv', '--output', str(bag)]) == 0
    stamps, joints = _frames(bag)
    expected = DEFAULT_START_NS + (np.array(TICKS) - TICKS[0]) * 100  # 100 ns ticks
    np.testing.assert_array_equal(stamps, expected)
    np.testing.assert_allclose(joints, positions, rtol=0, atol=1e-12)  # y up, as recorded
    custom = _custom_data(bag)
    assert (custom['ngc_ros.input_layout'], custom['ngc_ros.up_axis'],
            custom['ngc_ros.handedness']) == ('ntu-25', 'y', 'right')
    out = capsys.readouterr().out
    assert 'at their recorded stamps (median interval 33.0 ms, 1 lost)' in out
    assert "node parameters: input_layout: 'ntu-25', up_axis: 'y', handedness: 'right'" in out


def test_azure_kinect_bag_mapped_onto_ntu_25(tmp_path, capsys):
    joints = np.arange(32)
    lines = []
    for frame, stamp in enumerate([333500, 366888, 400211]):
        body = np.column_stack([10.0 * joints, np.full(32, -400.0 - frame), 2000.0 + joints])
        lines.append(azure_line(stamp, 1, body, [2] * 32))
        lines.append(azure_line(stamp, 2, body + 900.0, [2] * 32))  # body 2, fewer frames
        if frame == 2:
            lines.pop()
    path = write_azure_csv(tmp_path / 'azure_positions.csv', lines)
    bag = tmp_path / 'azure'
    assert convert([str(path), '--format', 'azure-kinect-csv', '--layout', 'ntu-25',
                    '--output', str(bag)]) == 0
    stamps, mapped = _frames(bag)
    np.testing.assert_array_equal(stamps - DEFAULT_START_NS, [0, 33_388_000, 66_711_000])
    assert mapped.shape == (3, 25, 3)
    pelvis = K4ABT_JOINT_NAMES.index('PELVIS')
    np.testing.assert_allclose(mapped[2, NTU.index('SpineBase')],
                               [10.0 * pelvis / 1000, -0.402, (2000.0 + pelvis) / 1000],
                               rtol=0, atol=1e-9)  # body 1, metres, y down as recorded
    custom = _custom_data(bag)
    assert (custom['ngc_ros.input_layout'], custom['ngc_ros.up_axis']) == ('ntu-25', '-y')
    assert "up_axis: '-y'" in capsys.readouterr().out


@pytest.mark.parametrize('option', [['--rate', '15'], ['--jitter-ms', '3'],
                                    ['--drop-prob', '0.1'], ['--gap-at', '0.1:0.1']])
def test_simulated_tracker_options_are_refused_for_recordings(tmp_path, capsys, option):
    path, _ = _kinect_file(tmp_path)
    with pytest.raises(SystemExit) as exit_info:
        convert([str(path), '--format', 'kinect-v2-csv', '--output', str(tmp_path / 'b'),
                 *option])
    assert exit_info.value.code == 2
    assert 'kinect-v2-csv recordings keep the stamps' in capsys.readouterr().err
    assert not (tmp_path / 'b').exists()


def test_unreadable_recording_is_a_clean_error(tmp_path, capsys):
    path, _ = _kinect_file(tmp_path)
    path.write_text(path.read_text().replace(',2,', ',x,', 1))
    assert convert([str(path), '--format', 'kinect-v2-csv', '--output',
                    str(tmp_path / 'out')]) == 4
    assert 'Ges09_test.csv:1: column' in capsys.readouterr().err
