"""The shared real CMU clips as labelled, resampled, remapped motion, also under the joint
names of the other cgspeed releases."""
from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from bag_helpers import SKELETON_TOPIC

from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.convert import main as convert
from ngc_ros.data.bvh import CGSPEED_METRES_PER_UNIT
from ngc_ros.data.cmu_bvh_names import cmu_bvh_joint_order
from ngc_ros.data.cmu_clips import ClipError, default_cmu_dir, load_clip, load_clips, resample
from ngc_ros.data.layouts import LayoutError, get_layout

WALK = default_cmu_dir() / '131_01.bvh'
#: The 31 joints of the cgspeed MotionBuilder-friendly release (``cmuconvert-mb2``), in file
#: order: the same tree as the 3ds Max-friendly files of shared/data/cmu, named otherwise.
MOTIONBUILDER_NAMES = (
    'Hips', 'LHipJoint', 'LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase', 'RHipJoint',
    'RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase', 'LowerBack', 'Spine', 'Spine1',
    'Neck', 'Neck1', 'Head', 'LeftShoulder', 'LeftArm', 'LeftForeArm', 'LeftHand',
    'LeftFingerBase', 'LeftHandIndex1', 'LThumb', 'RightShoulder', 'RightArm', 'RightForeArm',
    'RightHand', 'RightFingerBase', 'RightHandIndex1', 'RThumb')


def test_resample_interpolates_linearly():
    ramp = np.arange(13, dtype=float)[:, None] * (1.0, 2.0)  # 13 frames at 120 Hz = 0.1 s
    out = resample(ramp, 120.0, 25.0)
    # Output times 0, 0.04, 0.08 s = input frames 0, 4.8, 9.6.
    np.testing.assert_allclose(out, [[0.0, 0.0], [4.8, 9.6], [9.6, 19.2]])
    np.testing.assert_allclose(resample(ramp, 120.0, 120.0), ramp)
    with pytest.raises(ValueError, match='positive frame rates'):
        resample(ramp, 0.0, 25.0)


def test_all_shared_clips_load_with_their_readme_labels():
    clips = load_clips()
    assert {c.source.name: c.label for c in clips} == {
        '01_01.amc': 'jump', '11_01.amc': 'kick', '131_01.bvh': 'walk', '131_02.bvh': 'walk',
        '131_03.bvh': 'hop'}
    lengths = {c.source.stem: len(c.positions) for c in clips}
    assert lengths == {'01_01': 2751, '11_01': 597, '131_01': 994, '131_02': 1247,
                       '131_03': 1102}
    assert {c.layout for c in clips} == {'cmu-bvh-31', 'asf-cmu-31'}
    assert all(c.fps == pytest.approx(120.0, rel=1e-4) for c in clips)


def test_a_clip_is_z_up_resampled_and_mapped_to_ntu():
    clip = load_clip(default_cmu_dir() / '131_01.bvh', target_fps=25.0, target_layout='ntu-25')
    assert clip.layout == 'ntu-25' and clip.fps == 25.0
    assert clip.positions.shape == (993 * 25 // 120 + 1, 25, 3)
    # Frame 0's SpineBase is Kinect-like, the hip joints' midpoint, below CMU's root (the
    # Hips at Y = 16.9002 units, which becomes z) by about the hip joints' 1.64 units.
    ntu = get_layout('ntu-25')
    hips = clip.positions[0, [ntu.index('HipLeft'), ntu.index('HipRight')]]
    np.testing.assert_allclose(clip.positions[0, 0], hips.mean(axis=0), atol=1e-12)
    assert clip.positions[0, 0, 2] == pytest.approx((16.9002 - 1.64) * CGSPEED_METRES_PER_UNIT,
                                                    abs=0.5 * CGSPEED_METRES_PER_UNIT)
    # z is up: typically the head is over 1 m above the feet, which are near the floor.
    heights = np.median(clip.positions[..., 2], axis=0)
    assert heights[ntu.index('Head')] > heights[ntu.index('FootLeft')] + 1.0
    assert heights[ntu.index('FootRight')] < 0.15


def test_unknown_clips_and_unmappable_layouts_are_refused(tmp_path):
    with pytest.raises(ClipError, match='no known label'):
        load_clip(tmp_path / '99_01.bvh')
    with pytest.raises(ClipError, match="onto 'h36m-32'"):
        load_clip(default_cmu_dir() / '131_03.bvh', target_layout='h36m-32')
    with pytest.raises(FileNotFoundError, match='none of the CMU clips'):
        load_clips(tmp_path)


def renamed_walk(directory: Path, names: Sequence[str]) -> Path:
    """131_01.bvh as it is, its ROOT and JOINT names replaced in file order by ``names``."""
    text = WALK.read_text()
    new = dict(zip(re.findall(r'(?:ROOT|JOINT) (\S+)', text), names, strict=True))
    path = directory / WALK.name
    path.write_text(re.sub(r'(ROOT|JOINT) (\S+)', lambda m: f'{m[1]} {new[m[2]]}', text))
    return path


def bag_joints(path: Path, output: Path) -> np.ndarray:
    """The joints of the bag ``convert --format cmu-clips`` makes of a clip."""
    assert convert([str(path), '--format', 'cmu-clips', '--output', str(output)]) == 0
    return np.stack([joints_from_pose_array(m.decode()).joints
                     for m in BagReader(output).messages([SKELETON_TOPIC])])


def test_a_bvh_named_as_the_motionbuilder_release_loads_with_the_same_positions(tmp_path):
    path = renamed_walk(tmp_path, MOTIONBUILDER_NAMES)
    assert 'JOINT LeftFingerBase' in path.read_text() and 'JOINT lhand' not in path.read_text()
    original, renamed = load_clip(WALK), load_clip(path)
    assert renamed.layout == 'cmu-bvh-31'
    np.testing.assert_array_equal(renamed.positions, original.positions)
    # The command: convert used to refuse the file ("not those of layout").
    np.testing.assert_array_equal(bag_joints(path, tmp_path / 'renamed'),
                                  bag_joints(WALK, tmp_path / 'original'))


def test_an_unknown_naming_is_refused_naming_the_joints_that_do_not_match(tmp_path, capsys):
    unknown = {'LeftFingerBase': 'LeftPalm', 'RightHandIndex1': 'RightIndex'}
    path = renamed_walk(tmp_path, [unknown.get(name, name) for name in MOTIONBUILDER_NAMES])
    message = ("joints are not those of layout 'cmu-bvh-31' under any known naming (max, "
               "motionbuilder): 'LeftPalm', 'RightIndex' match none of its joints; the "
               "closest naming, 'motionbuilder', lacks 'LeftFingerBase', 'RightHandIndex1'")
    with pytest.raises(ClipError) as error:
        load_clip(path)
    assert str(error.value) == f'{path}: {message}'
    assert convert([str(path), '--format', 'cmu-clips', '--output',
                    str(tmp_path / 'out')]) == 4
    assert message in capsys.readouterr().err
    assert not (tmp_path / 'out').exists()


def test_a_naming_must_also_fit_the_tree_and_any_joint_order_is_put_right():
    layout = get_layout('cmu-bvh-31')
    names, parents = layout.joint_names, layout.parents
    assert cmu_bvh_joint_order(names, parents) == tuple(range(31))
    shuffled = np.random.default_rng(0).permutation(31)       # file joint k = layout joint
    position = np.argsort(shuffled)                           # layout joint j -> file joint
    order = cmu_bvh_joint_order([names[j] for j in shuffled],
                                [position[parents[j]] if parents[j] >= 0 else -1
                                 for j in shuffled])
    assert order == tuple(position)
    # MotionBuilder's names with elbow and wrist swapped: every name fits, the tree does not.
    swapped = [{'LeftForeArm': 'LeftHand', 'LeftHand': 'LeftForeArm'}.get(name, name)
               for name in MOTIONBUILDER_NAMES]
    with pytest.raises(LayoutError) as error:
        cmu_bvh_joint_order(swapped, parents)
    assert str(error.value) == (
        "joints named as in the 'motionbuilder' naming of layout 'cmu-bvh-31' but not in its "
        "tree: 'LeftHand' hangs from 'LeftArm', not from 'LeftForeArm'; 'LeftForeArm' hangs "
        "from 'LeftHand', not from 'LeftArm'; 'LeftFingerBase' hangs from 'LeftForeArm', not "
        "from 'LeftHand'; 'LThumb' hangs from 'LeftForeArm', not from 'LeftHand'")
