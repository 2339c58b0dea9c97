"""CMU (Li et al.) exp-map reader and 38-joint FK on files in the published layout."""
from pathlib import Path

import numpy as np
import pytest
from dataset_files import write_frames

from ngc_ros.data import cmu_li
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, forward_kinematics
from ngc_ros.data.motion_text import MissingMotionFileError, MotionFileError, UnknownNameError

SCALE = 70.0



def numbered_frames(count: int, first: int = 0) -> np.ndarray:
    frames = np.zeros((count, 117))
    frames[:, 0] = np.arange(first, first + count)
    return frames


def joint(name: str) -> int:
    return CMU_LI_SKELETON.joint_names.index(name)


def test_layout_constants():
    assert len(cmu_li.ACTIONS) == 8 and cmu_li.VALUES_PER_FRAME == 117
    assert CMU_LI_SKELETON.num_joints == 38


def test_files_are_taken_by_number_and_downsampled(tmp_path):
    folder = tmp_path / 'test' / 'walking'
    write_frames(folder / 'walking_10.txt', numbered_frames(3, first=1000))
    write_frames(folder / 'walking_2.txt', numbered_frames(5, first=200))
    write_frames(folder / 'walking_1.txt', numbered_frames(4, first=100))
    (folder / 'README').write_text('not a motion file\n')
    write_frames(tmp_path / 'test' / 'walking_extra' / 'walking_1.txt', numbered_frames(2))
    assert [n for n, _ in cmu_li.recording_paths(tmp_path, 'test', 'walking')] == [1, 2, 10]
    data = cmu_li.load_cmu_li(tmp_path, 'test', ['walking'])
    assert list(data) == [('walking', 1), ('walking', 2), ('walking', 10)]
    np.testing.assert_array_equal(data[('walking', 1)][:, 0], [100, 102])
    np.testing.assert_array_equal(data[('walking', 2)][:, 0], [200, 202, 204])
    np.testing.assert_array_equal(data[('walking', 10)][:, 0], [1000, 1002])


def test_h36m_width_file_is_rejected(tmp_path):
    path = tmp_path / 'train' / 'soccer' / 'soccer_1.txt'
    write_frames(path, np.zeros((2, 99)))
    with pytest.raises(MotionFileError, match=r'soccer_1\.txt:1: expected 117 .* found 99'):
        cmu_li.load_cmu_li(tmp_path, 'train', ['soccer'])


def test_missing_directories_and_unknown_names(tmp_path):
    with pytest.raises(MissingMotionFileError, match=r'test[/\\]jumping: CMU action directory'):
        cmu_li.load_cmu_li(tmp_path, 'test', ['jumping'])
    (tmp_path / 'test' / 'jumping').mkdir(parents=True)
    with pytest.raises(MissingMotionFileError, match='no jumping_N.txt files'):
        cmu_li.load_cmu_li(tmp_path, 'test', ['jumping'])
    with pytest.raises(UnknownNameError, match="unknown CMU action 'swimming'"):
        cmu_li.load_cmu_li(tmp_path, 'test', ['swimming'])
    with pytest.raises(UnknownNameError, match="unknown CMU split 'val'"):
        cmu_li.load_cmu_li(tmp_path, 'val', ['jumping'])


def test_zero_exp_maps_give_the_rest_pose_of_scaled_offsets():
    positions = forward_kinematics(CMU_LI_SKELETON, np.zeros(117))
    assert positions.shape == (38, 3)
    np.testing.assert_allclose(positions[joint('LeftFoot')],
                               SCALE * np.array([1.65674 + 2.59720 + 2.49236,
                                                 -1.80282 - 7.13576 - 6.84770, 0.62477]))
    np.testing.assert_allclose(positions[joint('HeadSite')],
                               SCALE * np.array([0.01961 + 0.01021 + 0.00713 + 0.03429 + 0.01305,
                                                 2.05450 + 2.06436 + 1.56711 + 1.56041 + 1.62560,
                                                 -0.14112 - 0.05921 + 0.14968 - 0.10006
                                                 - 0.05265]))


def test_root_quarter_turn_about_y_turns_the_whole_body():
    frames = np.zeros((2, 117))
    frames[1, 3:6] = [0.0, np.pi / 2, 0.0]
    rest, turned = forward_kinematics(CMU_LI_SKELETON, frames)
    # Row vectors: (x, y, z) @ Ry(90 deg) = (-z, y, x).
    np.testing.assert_allclose(turned, rest[:, [2, 1, 0]] * [-1, 1, 1], atol=1e-9)


def write_partial_release(root: Path) -> None:
    """Like the public copy: an action missing from each split. Root x = 10 * file + action id."""
    for action, numbers in (('jumping', (1, 2, 3)), ('walking', (1, 2)), ('soccer', (1,))):
        for n in numbers:
            frames = numbered_frames(80)
            frames[:, 0] = 10 * n + cmu_li.ACTIONS.index(action)
            write_frames(root / 'train' / action / f'{action}_{n}.txt', frames)
    for action in ('walking', 'washwindow'):
        write_frames(root / 'test' / action / f'{action}_1.txt', numbered_frames(80))


def test_available_actions_name_what_each_split_lacks(tmp_path):
    write_partial_release(tmp_path)
    present, absent = cmu_li.available_actions(tmp_path, 'train')
    assert present == ('jumping', 'soccer', 'walking')
    assert 'washwindow' in absent and 'basketball' in absent
    assert cmu_li.available_actions(tmp_path, 'test', ['walking', 'washwindow', 'running']) == (
        ('walking', 'washwindow'), ('running',))


def test_training_data_never_reads_the_test_split_and_holds_out_a_training_file(tmp_path):
    from ngc_ros.training.data_sources import cmu_li_data
    write_partial_release(tmp_path)
    data = cmu_li_data(tmp_path, tau=4, horizon=3, stride=2)
    assert data.class_names == ('jumping', 'soccer', 'walking')
    assert 'skipped (no training files)' in data.description
    assert 'washwindow' in data.description and 'jumping_3, walking_2' in data.description
    ids = {name: cmu_li.ACTIONS.index(name) for name in data.class_names}
    root_x = lambda windows: set(np.unique(windows.observed[:, :, 0, 0]).astype(int))  # noqa: E731
    # Validation: the highest-numbered file of every action with two or more files.
    assert root_x(data.val) == {30 + ids['jumping'], 20 + ids['walking']}
    assert root_x(data.train) == {10 + ids['jumping'], 20 + ids['jumping'],
                                  10 + ids['walking'], 10 + ids['soccer']}
    # 40 frames a file after the 2x downsampling: (40 - 7) // 2 + 1 windows at stride 2.
    assert len(data.train) == 4 * 17 and len(data.val) == 2 * 34
    labels = dict(zip(data.train.observed[:, 0, 0, 0].astype(int), data.train.labels[:, 0],
                      strict=True))
    assert labels[10 + ids['soccer']] == data.class_names.index('soccer')


@pytest.mark.parametrize('phases', [1, 2])
def test_a_refit_also_trains_on_the_held_out_files_and_says_so(tmp_path, phases):
    """The final fit: every training file trains (the held-out ones with all phases),
    the validation windows stay the same even-frame windows, and the description
    says they were trained on."""
    from ngc_ros.training.data_sources import cmu_li_data
    write_partial_release(tmp_path)
    held = cmu_li_data(tmp_path, tau=4, horizon=3, stride=2, phases=phases)
    refit = cmu_li_data(tmp_path, tau=4, horizon=3, stride=2, phases=phases, refit=True)
    ids = {name: cmu_li.ACTIONS.index(name) for name in refit.class_names}
    root_x = lambda windows: set(np.unique(windows.observed[:, :, 0, 0]).astype(int))  # noqa: E731
    assert root_x(refit.train) == root_x(held.train) | {30 + ids['jumping'], 20 + ids['walking']}
    assert len(refit.train) == phases * 6 * 17
    np.testing.assert_array_equal(refit.val.observed, held.val.observed)
    np.testing.assert_array_equal(refit.val.future, held.val.future)
    assert 'refit: also trained on' in refit.description
    assert 'refit:' not in held.description


def test_the_validation_split_is_the_held_out_training_file(tmp_path):
    """evaluate --split validation reads what training holds out, and nothing else."""
    write_partial_release(tmp_path)
    assert cmu_li.available_actions(tmp_path, cmu_li.VALIDATION) == (
        ('jumping', 'walking'), tuple(a for a in cmu_li.ACTIONS if a not in ('jumping', 'walking')))
    data = cmu_li.load_cmu_li(tmp_path, cmu_li.VALIDATION, ['jumping', 'walking'])
    assert list(data) == [('jumping', 3), ('walking', 2)]
    ids = {name: cmu_li.ACTIONS.index(name) for name in ('jumping', 'walking')}
    assert data[('jumping', 3)][0, 0] == 30 + ids['jumping']
    with pytest.raises(MissingMotionFileError, match='one training file only'):
        cmu_li.load_cmu_li(tmp_path, cmu_li.VALIDATION, ['soccer'])


@pytest.mark.parametrize('phases', [1, 2])
def test_a_second_phase_adds_the_odd_frames_to_training_only(tmp_path, phases):
    """Root y = the stored frame index: every window steps 2 stored frames; phase 2 adds
    windows of odd frames to training, validation keeps the even ones."""
    from ngc_ros.training.data_sources import cmu_li_data
    write_partial_release(tmp_path)
    for path in tmp_path.glob('train/*/*.txt'):
        frames = np.loadtxt(path, delimiter=',')
        frames[:, 1] = np.arange(len(frames))
        write_frames(path, frames)
    data = cmu_li_data(tmp_path, tau=4, horizon=3, stride=2, phases=phases)
    for windows in (data.train, data.val):
        stored = np.concatenate((windows.observed, windows.future), axis=1)[:, :, 0, 1]
        np.testing.assert_allclose(np.diff(stored, axis=1), 2.0, atol=1e-9)
    starts = np.rint(data.train.observed[:, 0, 0, 1]).astype(int)
    assert set(starts % 2) == set(range(phases))
    assert set(np.rint(data.val.observed[:, 0, 0, 1]).astype(int) % 2) == {0}
    assert len(data.train) == phases * 4 * 17 and len(data.val) == 2 * 34
    assert f'{phases} downsampling phase(s)' in data.description
    with pytest.raises(ValueError, match='phases must be 1..2'):
        cmu_li_data(tmp_path, tau=4, horizon=3, phases=3)
