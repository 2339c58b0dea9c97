"""NTU RGB+D skeleton files, names, splits and action names."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from dataset_files import body_block

from ngc_ros.data.ntu import (
    CS_TRAIN_SUBJECTS,
    NTU60_ACTIONS,
    SKELETON_FOLDER,
    NtuFormatError,
    SkippedSamples,
    action_name,
    benchmark_folder,
    benchmark_samples,
    find_skeleton_files,
    parse_ntu_name,
    read_samples,
    read_skeleton,
    split,
)
from ngc_ros.data.ntu_missing_skeletons import MISSING_SKELETONS

STILL_ID = '72057594037931101'
MOVING_ID = '72057594037931102'
SPURIOUS_ID = '72057594037931103'


def joints_of(body: int, frame: int, moving: bool) -> np.ndarray:
    """Known joint positions: joint j of a body at x = body + j / 100, moving along z."""
    joints = np.zeros((25, 3))
    joints[:, 0] = body + np.arange(25) / 100
    joints[:, 1] = 0.5
    joints[:, 2] = 3.0 + (0.25 * frame if moving else 0.0)
    return joints



def sample(frames: list[list[tuple[str, np.ndarray]]]) -> str:
    lines = [str(len(frames))]
    for bodies in frames:
        lines.append(str(len(bodies)))
        for body_id, joints in bodies:
            lines.extend(body_block(body_id, joints))
    return '\n'.join(lines) + '\n'


def three_frames() -> str:
    """Frame 1: still body only; frames 2-3: still + moving; frame 3 adds a spurious body."""
    return sample([
        [(STILL_ID, joints_of(0, 0, False))],
        [(STILL_ID, joints_of(0, 1, False)), (MOVING_ID, joints_of(1, 1, True))],
        [(STILL_ID, joints_of(0, 2, False)), (MOVING_ID, joints_of(1, 2, True)),
         (SPURIOUS_ID, joints_of(2, 2, False))],
    ])


def write(tmp_path, text: str, name: str = 'S001C002P003R002A013.skeleton'):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_bodies_are_read_ranked_by_motion(tmp_path):
    skeleton = read_skeleton(write(tmp_path, three_frames()))
    assert skeleton.joints.shape == (3, 2, 25, 3)
    assert skeleton.body_count.tolist() == [1, 2, 3]
    # The moving body takes slot 0; it is absent (zeros) in frame 1.
    assert not skeleton.joints[0, 0].any()
    np.testing.assert_allclose(skeleton.joints[2, 0], joints_of(1, 2, True))
    np.testing.assert_allclose(skeleton.joints[1, 0, 24], [1.24, 0.5, 3.25])
    # The still body (slot 1) is in every frame; the spurious one was dropped.
    np.testing.assert_allclose(skeleton.joints[:, 1], [joints_of(0, f, False) for f in range(3)])
    assert (skeleton.action, skeleton.subject, skeleton.camera, skeleton.setup,
            skeleton.replication) == (13, 3, 2, 1, 2)


def test_more_slots_keep_every_body_in_order_of_appearance_among_equals(tmp_path):
    skeleton = read_skeleton(write(tmp_path, three_frames()), max_bodies=4)
    assert skeleton.joints.shape == (3, 4, 25, 3)
    np.testing.assert_allclose(skeleton.joints[2, 2], joints_of(2, 2, False))
    assert not skeleton.joints[:2, 2].any() and not skeleton.joints[:, 3].any()


def test_a_frame_without_bodies_is_zeros(tmp_path):
    text = sample([[], [(STILL_ID, joints_of(0, 1, False))]])
    skeleton = read_skeleton(write(tmp_path, text), max_bodies=1)
    assert skeleton.body_count.tolist() == [0, 1]
    assert not skeleton.joints[0].any() and skeleton.joints[1].any()


def test_truncated_file_names_the_line(tmp_path):
    lines = three_frames().splitlines()
    path = write(tmp_path, '\n'.join(lines[:40]) + '\n')
    with pytest.raises(NtuFormatError, match=r'A013.skeleton:41: file ended while reading '
                                             r'joint 9 of frame 2 body 1'):
        read_skeleton(path)


def test_wrong_joint_count_names_the_line(tmp_path):
    text = sample([[(STILL_ID, joints_of(0, 0, False))]]).replace('\n25\n', '\n24\n', 1)
    with pytest.raises(NtuFormatError, match=r':4: frame 1 body 1 has 24 joints, expected 25'):
        read_skeleton(write(tmp_path, text))


def test_short_joint_line_and_trailing_garbage_are_refused(tmp_path):
    good = sample([[(STILL_ID, joints_of(0, 0, False))]])
    lines = good.splitlines()
    lines[6] = ' '.join(lines[6].split()[:11])
    with pytest.raises(NtuFormatError, match=r':7: joint 3 of frame 1 body 1 needs 12 values'):
        read_skeleton(write(tmp_path, '\n'.join(lines)))
    with pytest.raises(NtuFormatError, match=r':31: unexpected content'):
        read_skeleton(write(tmp_path, good + '\n1\n'))


def test_sample_names_and_action_names():
    name = parse_ntu_name('/data/nturgbd/S017C003P020R002A060.skeleton')
    assert (name.setup, name.camera, name.subject, name.replication, name.action) == (
        17, 3, 20, 2, 60)
    with pytest.raises(NtuFormatError, match='not an NTU sample name'):
        parse_ntu_name('S01C002P003R002A013.skeleton')
    assert len(NTU60_ACTIONS) == 60
    assert action_name(1) == 'drink water'
    assert action_name(23) == 'hand waving'
    assert action_name(60) == 'walking apart from each other'
    with pytest.raises(ValueError, match='1..60'):
        action_name(61)


def test_standard_splits():
    paths = ['S001C001P001R001A001.skeleton', 'S001C002P003R001A001.skeleton',
             'S001C003P038R001A001.skeleton', 'S002C001P040R002A010.skeleton']
    train, test = split(paths, 'CS')
    assert [p.name[:16] for p in train] == ['S001C001P001R001', 'S001C003P038R001']
    assert [p.name[:16] for p in test] == ['S001C002P003R001', 'S002C001P040R002']
    train, test = split(paths, 'CV')
    assert [p.name[8:12] for p in train] == ['P003', 'P038']
    assert len(CS_TRAIN_SUBJECTS) == 20
    with pytest.raises(ValueError, match="'CS' or 'CV'"):
        split(paths, 'XS')


def test_a_non_finite_coordinate_names_its_joint_line_and_other_columns_do_not_count(tmp_path):
    lines = sample([[(STILL_ID, joints_of(0, 0, False))]]).splitlines()
    # Line 5 is the body's first joint (frame count, body count, body line, joint count).
    for column, value in ((1, 'nan'), (2, '-inf')):
        bad = lines.copy()
        words = bad[6].split()
        words[column] = value
        bad[6] = ' '.join(words)
        with pytest.raises(NtuFormatError, match=r':7: joint 3 of frame 1 body 1 has a NaN or '
                                                 r'infinite x, y or z'):
            read_skeleton(write(tmp_path, '\n'.join(bad)))
    depth_nan = lines.copy()
    words = depth_nan[6].split()
    words[3] = 'nan'                      # depthX: not a coordinate the reader keeps
    depth_nan[6] = ' '.join(words)
    joints = read_skeleton(write(tmp_path, '\n'.join(depth_nan))).joints
    np.testing.assert_allclose(joints[0, 0], joints_of(0, 0, False))


def test_the_published_missing_skeleton_list():
    assert len(MISSING_SKELETONS) == 302
    names = [parse_ntu_name(name) for name in MISSING_SKELETONS]
    assert all(1 <= n.setup <= 17 and 1 <= n.action <= 60 for n in names)
    assert {'S001C002P005R002A008', 'S017C003P020R001A059'} <= MISSING_SKELETONS
    # The literature's split sizes (CS 40 091 / 16 487, CV 37 646 / 18 932 of 40 320 /
    # 16 560 and 37 920 / 18 960) leave out 229 / 73 (CS) and 274 / 28 (CV) of them.
    for protocol, counts in (('CS', (229, 73)), ('CV', (274, 28))):
        train, test = split([f'{name}.skeleton' for name in MISSING_SKELETONS], protocol)
        assert (len(train), len(test)) == counts


def test_the_benchmark_leaves_out_listed_and_ntu120_samples():
    names = ('S001C002P005R002A008', 'S001C001P001R001A001', 'S018C001P008R001A061',
             'S001C001P001R001A060')
    skipped = SkippedSamples()
    kept = benchmark_samples([Path(f'{n}.skeleton') for n in names], skipped)
    assert [p.stem for p in kept] == ['S001C001P001R001A001', 'S001C001P001R001A060']
    assert skipped.listed_missing == ['S001C002P005R002A008.skeleton']
    assert skipped.beyond_ntu60 == ['S018C001P008R001A061.skeleton']
    assert skipped.summary() == ('skipped: 1 on the missing-skeleton list, 1 NTU-120 '
                                 '(action > 60), 0 unreadable')
    assert skipped.record() == {'listed_missing': 1, 'beyond_ntu60': 1, 'unreadable': {}}


def test_the_archive_folder_is_found_below_the_data_dir(tmp_path):
    inner = tmp_path / SKELETON_FOLDER
    inner.mkdir()
    path = write(inner, three_frames())
    assert find_skeleton_files(tmp_path) == [path]
    assert find_skeleton_files(inner) == [path]
    with pytest.raises(FileNotFoundError, match=r'no NTU \*.skeleton files here or in .*'
                                                r'nturgb\+d_skeletons'):
        find_skeleton_files(tmp_path / 'elsewhere')
    second = write(inner, three_frames(), 'S001C001P002R001A001.skeleton')
    stray = write(tmp_path, three_frames(), 'S001C001P001R001A001.skeleton')
    assert find_skeleton_files(tmp_path) == [second, path]     # the fuller folder wins
    write(tmp_path, three_frames(), 'S001C001P003R001A001.skeleton')
    write(tmp_path, three_frames(), 'S001C001P004R001A001.skeleton')
    assert find_skeleton_files(tmp_path)[0] == stray


def test_a_folder_of_excluded_samples_only_is_refused_with_the_counts(tmp_path):
    write(tmp_path, three_frames(), 'S001C002P005R002A008.skeleton')
    write(tmp_path, three_frames(), 'S018C001P008R001A061.skeleton')
    with pytest.raises(FileNotFoundError, match=r'no NTU-60 benchmark samples left \(skipped: 1 '
                                                r'on the missing-skeleton list, 1 NTU-120'):
        benchmark_folder(tmp_path)


def test_a_malformed_file_is_passed_over_and_named(tmp_path):
    good = write(tmp_path, three_frames(), 'S001C001P001R001A001.skeleton')
    empty = write(tmp_path, '', 'S001C001P002R001A002.skeleton')
    skipped = SkippedSamples()
    read = list(read_samples([empty, good], skipped))
    assert [path for path, _ in read] == [good]
    np.testing.assert_array_equal(read[0][1].joints, read_skeleton(good).joints)
    assert list(skipped.unreadable) == [empty.name]
    assert 'file ended while reading the frame count' in skipped.unreadable[empty.name]
    assert skipped.summary().endswith('1 unreadable (S001C001P002R001A002.skeleton)')
