"""H3.6M exp-map reader and 32-joint forward kinematics on files in the published layout."""

from pathlib import Path

import numpy as np
import pytest
from dataset_files import write_frames

from ngc_ros.data import h36m
from ngc_ros.data.expmap_skeletons import H36M_SKELETON, FrameLayoutError, forward_kinematics
from ngc_ros.data.motion_text import MissingMotionFileError, MotionFileError, UnknownNameError


def numbered_frames(count: int) -> np.ndarray:
    """Frames whose value 0 (root x) is the frame number, so picked frames can be told apart."""
    frames = np.zeros((count, 99))
    frames[:, 0] = np.arange(count)
    return frames


def joint(name: str) -> int:
    return H36M_SKELETON.joint_names.index(name)


def test_layout_constants():
    assert len(h36m.ACTIONS) == 15 and h36m.VALUES_PER_FRAME == 99
    assert H36M_SKELETON.num_joints == 32
    assert h36m.train_subjects() == (1, 6, 7, 8, 9, 11)
    assert h36m.train_subjects(hold_out_validation=True) == (1, 6, 7, 8, 9)
    assert h36m.TEST_SUBJECT not in h36m.train_subjects()


def test_load_reads_every_subaction_and_keeps_every_second_frame(tmp_path):
    write_frames(tmp_path / 'S5' / 'walking_1.txt', numbered_frames(7))
    write_frames(tmp_path / 'S5' / 'walking_2.txt', numbered_frames(4))
    data = h36m.load_h36m(tmp_path, [5], ['walking'])
    assert sorted(data) == [(5, 'walking', 1), (5, 'walking', 2)]
    np.testing.assert_array_equal(data[(5, 'walking', 1)][:, 0], [0, 2, 4, 6])
    np.testing.assert_array_equal(data[(5, 'walking', 2)][:, 0], [0, 2])
    full = h36m.load_h36m(tmp_path, [5], ['walking'], downsample=1)
    assert full[(5, 'walking', 1)].shape == (7, 99)


def test_values_are_read_in_file_order(tmp_path):
    frames = np.arange(2 * 99, dtype=float).reshape(2, 99) / 8.0
    path = tmp_path / 'S1' / 'eating_1.txt'
    write_frames(path, frames)
    np.testing.assert_array_equal(h36m.read_recording(path), frames)


def test_wrong_column_count_names_file_and_line(tmp_path):
    path = tmp_path / 'S5' / 'walking_1.txt'
    write_frames(path, np.zeros((3, 99)))
    lines = path.read_text().splitlines()
    lines[1] += ',0.5'
    path.write_text('\n'.join(lines) + '\n')
    with pytest.raises(MotionFileError, match=r'walking_1\.txt:2: expected 99 .* found 100'):
        h36m.read_recording(path)


@pytest.mark.parametrize('bad', ['abc', 'nan', ''])
def test_non_numeric_value_names_line_and_column(tmp_path, bad):
    path = tmp_path / 'S5' / 'walking_1.txt'
    write_frames(path, np.zeros((3, 99)))
    lines = path.read_text().splitlines()
    fields = lines[2].split(',')
    fields[4] = bad
    lines[2] = ','.join(fields)
    path.write_text('\n'.join(lines) + '\n')
    with pytest.raises(MotionFileError, match=r':3: column 5 is .*not a finite number'):
        h36m.read_recording(path)


def test_missing_file_directory_and_unknown_names(tmp_path):
    write_frames(tmp_path / 'S5' / 'walking_1.txt', np.zeros((2, 99)))
    with pytest.raises(MissingMotionFileError, match=r'walking_2\.txt: motion file not found'):
        h36m.load_h36m(tmp_path, [5], ['walking'])
    with pytest.raises(FileNotFoundError):  # also a FileNotFoundError ...
        h36m.load_h36m(tmp_path / 'nowhere', [5], ['walking'])
    with pytest.raises(ValueError, match='data directory not found'):  # ... and a ValueError
        h36m.load_h36m(tmp_path / 'nowhere', [5], ['walking'])
    with pytest.raises(UnknownNameError, match="unknown H3.6M action 'jogging'"):
        h36m.load_h36m(tmp_path, [5], ['jogging'])
    with pytest.raises(UnknownNameError, match=r'unknown H3.6M subjects \[2\]'):
        h36m.load_h36m(tmp_path, [2], ['walking'])


def test_a_copy_missing_files_is_read_without_them_when_asked(tmp_path):
    """Files absent from a copy of the release are left out and named, the others read."""
    write_frames(tmp_path / 'S5' / 'walking_2.txt', numbered_frames(4))
    write_frames(tmp_path / 'S6' / 'walking_1.txt', numbered_frames(6))
    missing: list[str] = []
    data = h36m.load_h36m(tmp_path, [5, 6], ['walking'], missing=missing)
    assert sorted(data) == [(5, 'walking', 2), (6, 'walking', 1)]
    assert missing == ['S5/walking_1', 'S6/walking_2']
    np.testing.assert_array_equal(data[(6, 'walking', 1)][:, 0], [0, 2, 4])


def test_evaluation_splits_offer_the_actions_whose_files_the_protocol_needs(tmp_path):
    """The test split needs both of S5's files (the eight draws take four from each), the
    validation split one of S11's; xz-compressed files count as present."""
    import lzma
    write_frames(tmp_path / 'S5' / 'walking_1.txt', numbered_frames(4))
    write_frames(tmp_path / 'S5' / 'walking_2.txt', numbered_frames(4))
    write_frames(tmp_path / 'S5' / 'eating_1.txt', numbered_frames(4))
    write_frames(tmp_path / 'S11' / 'eating_2.txt', numbered_frames(4))
    text = (tmp_path / 'S5' / 'eating_1.txt').read_bytes()
    (tmp_path / 'S5' / 'smoking_1.txt.xz').write_bytes(lzma.compress(text))
    (tmp_path / 'S5' / 'smoking_2.txt.xz').write_bytes(lzma.compress(text))
    actions = ('walking', 'eating', 'smoking')
    assert h36m.available_actions(tmp_path, 'test', actions) == (
        ('walking', 'smoking'), ('eating',))
    assert h36m.available_actions(tmp_path, 'validation', actions) == (
        ('eating',), ('walking', 'smoking'))
    with pytest.raises(ValueError, match='unknown H3.6M split'):
        h36m.available_actions(tmp_path, 'train', actions)
    with pytest.raises(UnknownNameError):
        h36m.available_actions(tmp_path, 'test', ['jogging'])


@pytest.mark.parametrize('given', ['unpacked', 'unpacked/h3.6m', 'unpacked/h3.6m/dataset'])
def test_the_archive_unpacked_is_read_from_any_folder_above_the_subjects(tmp_path, given):
    frames = numbered_frames(4)
    write_frames(tmp_path / 'unpacked' / 'h3.6m' / 'dataset' / 'S5' / 'walking_1.txt', frames)
    write_frames(tmp_path / 'unpacked' / 'h3.6m' / 'dataset' / 'S5' / 'walking_2.txt', frames)
    assert h36m.dataset_root(tmp_path / given) == tmp_path / 'unpacked' / 'h3.6m' / 'dataset'
    data = h36m.load_h36m(tmp_path / given, [5], ['walking'])
    np.testing.assert_array_equal(data[(5, 'walking', 1)][:, 0], [0, 2])


def test_the_folder_with_most_subjects_wins_and_one_with_none_is_named(tmp_path):
    for subject in (1, 5, 11):
        (tmp_path / 'h3.6m' / 'dataset' / f'S{subject}').mkdir(parents=True)
    (tmp_path / 'S11').mkdir()        # a stray copy beside the archive's folder
    assert h36m.dataset_root(tmp_path) == tmp_path / 'h3.6m' / 'dataset'
    (tmp_path / 'empty').mkdir()
    with pytest.raises(MissingMotionFileError, match=r'no H3.6M subject folders .* here or in '
                                                     r'.*empty/dataset, .*empty/h3.6m/dataset'):
        h36m.load_h36m(tmp_path / 'empty', [5], ['walking'])


def test_empty_file_is_rejected(tmp_path):
    path = tmp_path / 'S5' / 'walking_1.txt'
    path.parent.mkdir(parents=True)
    path.write_text('\n')
    with pytest.raises(MotionFileError, match='no frames'):
        h36m.read_recording(path)


def test_zero_exp_maps_give_the_rest_pose_of_cumulative_offsets():
    frame = np.zeros(99)
    frame[:3] = [10.0, 20.0, 30.0]  # root position shifts every joint
    positions = forward_kinematics(H36M_SKELETON, frame)
    assert positions.shape == (32, 3)
    root = np.array([10.0, 20.0, 30.0])
    np.testing.assert_allclose(positions[joint('RightFoot')],
                               root + [-132.948591, -442.894612 - 454.206447, 0.0])
    np.testing.assert_allclose(positions[joint('LeftToeSite')],
                               root + [132.948826, -442.894413 - 454.206590,
                                       162.767426 + 74.999948])
    head_height = 0.1 + 233.383263 + 257.077681 + 121.134938 + 115.002227
    np.testing.assert_allclose(positions[joint('HeadSite')], root + [0.0, head_height, 0.0])


def test_quarter_turn_at_the_right_hip_swings_only_the_right_leg():
    frames = np.zeros((2, 99))
    hip = joint('RightUpLeg')
    frames[1, 3 + 3 * hip:6 + 3 * hip] = [0.0, 0.0, np.pi / 2]
    rest, turned = forward_kinematics(H36M_SKELETON, frames)
    # Row-vector convention (offset @ R): (0, -l, 0) @ Rz(90 deg) = (-l, 0, 0).
    np.testing.assert_allclose(turned[joint('RightLeg')], [-132.948591 - 442.894612, 0, 0],
                               atol=1e-9)
    np.testing.assert_allclose(turned[joint('RightFoot')],
                               [-132.948591 - 442.894612 - 454.206447, 0, 0], atol=1e-9)
    # The toe bone points along z, which a turn about z leaves alone.
    np.testing.assert_allclose(turned[joint('RightToeBase')] - turned[joint('RightFoot')],
                               [0, 0, 162.767078], atol=1e-9)
    moved = np.flatnonzero(np.abs(turned - rest).max(axis=1) > 1e-9)
    assert [H36M_SKELETON.joint_names[j] for j in moved] == [
        'RightLeg', 'RightFoot', 'RightToeBase', 'RightToeSite']


def test_fk_rejects_frames_of_another_layout():
    with pytest.raises(FrameLayoutError, match='h36m frames need 99 values'):
        forward_kinematics(H36M_SKELETON, np.zeros((4, 117)))


SHARED_H36M = Path(__file__).resolve().parents[4] / 'shared' / 'data' / 'h36m'


def _turn_about_y(angle: float) -> np.ndarray:
    """Rodrigues' rotation by ``angle`` about y (the release's vertical axis), written out."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def test_the_root_steps_are_taken_in_the_previous_orientation():
    frames = np.zeros((3, h36m.VALUES_PER_FRAME))
    frames[1, :3] = (0.0, 0.0, 10.0)          # 10 mm forward, then a quarter turn left
    frames[1, 3:6] = (0.0, np.pi / 2, 0.0)
    frames[2, :3] = (0.0, 0.0, 10.0)          # 10 mm forward in the turned frame
    absolute = h36m.absolute_root(frames)
    np.testing.assert_allclose(absolute[1, :3], (0.0, 0.0, 10.0), atol=1e-12)
    np.testing.assert_allclose(absolute[2, :3], (0.0, 0.0, 10.0) + (0.0, 0.0, 10.0)
                               @ _turn_about_y(np.pi / 2), atol=1e-12)
    np.testing.assert_allclose(absolute[2, :3], (-10.0, 0.0, 10.0), atol=1e-12)
    np.testing.assert_allclose(absolute[2, 3:6], (0.0, np.pi / 2, 0.0), atol=1e-12)
    np.testing.assert_array_equal(absolute[:, 6:], frames[:, 6:])   # the joints untouched


def test_a_constant_step_and_turn_walk_a_circle_of_the_known_radius():
    step_mm, steps_per_lap = 10.0, 600
    turn = 2.0 * np.pi / steps_per_lap
    frames = np.zeros((steps_per_lap + 1, h36m.VALUES_PER_FRAME))
    frames[1:, 2], frames[1:, 4] = step_mm, turn
    path = h36m.recording_positions(frames)[1:, 0, :2]      # z up: the horizontal plane
    # One lap of a regular polygon of side 10 mm and exterior angle 2 pi / 600: its
    # vertices lie on the circumcircle of radius 10 / (2 sin(pi / 600)) around their mean.
    radius = step_mm / (2.0 * np.sin(turn / 2.0)) / 1000.0
    np.testing.assert_allclose(np.linalg.norm(np.diff(path, axis=0), axis=1),
                               step_mm / 1000.0, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(path - path.mean(axis=0), axis=1), radius,
                               rtol=1e-9)


@pytest.mark.skipif(not (SHARED_H36M / 'S1').is_dir(),
                    reason='the Human3.6M release is not in ../shared/data/h36m')
def test_a_real_walker_travels_and_the_stance_foot_stays_planted():
    frames = h36m.read_recording(h36m.recording_path(h36m.dataset_root(SHARED_H36M), 1,
                                                     'walking', 1))
    positions = h36m.recording_positions(frames)
    fps = h36m.RECORDED_RATE_HZ
    root_speed = np.linalg.norm(np.diff(positions[:, 0, :2], axis=0), axis=1) * fps
    names = H36M_SKELETON.joint_names
    feet = positions[:, [names.index('RightFoot'), names.index('LeftFoot')], :2]
    slower_foot = np.linalg.norm(np.diff(feet, axis=0), axis=2).min(axis=1) * fps
    assert np.median(root_speed) > 0.4                   # m/s: the person walks
    assert np.median(slower_foot) < 0.1                  # and does not skate
