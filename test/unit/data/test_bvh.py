"""BVH parsing and forward kinematics: a hand-computed file and the real CMU clips."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.bvh import CGSPEED_METRES_PER_UNIT, BvhFormatError, bvh_positions, read_bvh
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.kinematics import y_up_to_z_up

CMU = default_cmu_dir()

# Root: offset (0.5, 0, 0) plus position channels, rotation channels in Z X Y order.
# Arm: offset (0, 1, 0), channels in X Y Z order, end site at (1, 0, 0).
TWO_JOINTS = """HIERARCHY
ROOT Base
{
  OFFSET 0.5 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Arm
  {
    OFFSET 0 1 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 1 0 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.04
0.5 2 3 90 0 0 90 90 0
0 0 0 0 0 0 0 0 0
"""


def write(tmp_path, text: str):
    path = tmp_path / 'clip.bvh'
    path.write_text(text)
    return path


def test_hierarchy_and_motion_are_read(tmp_path):
    motion = read_bvh(write(tmp_path, TWO_JOINTS))
    assert motion.joint_names == ('Base', 'Arm', 'Arm_End')
    assert motion.parents == (-1, 0, 1)
    assert motion.end_sites == (False, False, True)
    assert motion.channels[1] == ('Xrotation', 'Yrotation', 'Zrotation')
    assert motion.offsets.tolist() == [[0.5, 0, 0], [0, 1, 0], [1, 0, 0]]
    assert motion.motion.shape == (2, 9)
    assert motion.frame_time_s == 0.04 and motion.fps == pytest.approx(25.0)


def test_forward_kinematics_is_intrinsic_in_channel_order(tmp_path):
    motion = read_bvh(write(tmp_path, TWO_JOINTS))
    positions = bvh_positions(motion, end_sites=True)
    # Frame 1: root at offset + channels = (1, 2, 3), turned Rz(90).
    # Arm = root + Rz(90) (0, 1, 0) = (0, 2, 3).
    # Tip = arm + Rz(90) Rx(90) Ry(90) (1, 0, 0) = arm + Rz(90) Rx(90) (0, 0, -1)
    #     = arm + Rz(90) (0, 1, 0) = (-1, 2, 3). (Extrinsic order would give (0, 2, 2).)
    np.testing.assert_allclose(positions[0], [[1, 2, 3], [0, 2, 3], [-1, 2, 3]], atol=1e-12)
    np.testing.assert_allclose(positions[1], [[0.5, 0, 0], [0.5, 1, 0], [1.5, 1, 0]],
                               atol=1e-12)
    np.testing.assert_allclose(bvh_positions(motion, scale=2.0, end_sites=True),
                               2 * positions, atol=1e-12)
    assert bvh_positions(motion).shape == (2, 2, 3)


def test_real_cmu_clip_matches_the_readme_and_a_human_skeleton():
    motion = read_bvh(CMU / '131_01.bvh')
    assert motion.frame_count == 994
    assert motion.fps == pytest.approx(120.0, rel=1e-4)
    assert len(motion.names()) == 31 and len(motion.names(end_sites=True)) == 38
    assert motion.channels[0] == ('Xposition', 'Yposition', 'Zposition', 'Zrotation',
                                  'Yrotation', 'Xrotation')
    assert motion.channels[motion.joint_names.index('LeftElbow')] == (
        'Zrotation', 'Xrotation', 'Yrotation')
    assert motion.motion.shape == (994, 6 + 30 * 3)
    positions = bvh_positions(motion, CGSPEED_METRES_PER_UNIT)
    names = motion.names()
    # Frame 1 starts "5.2300 16.9002 -33.8986": the root position in cgspeed units.
    np.testing.assert_allclose(positions[0, 0], np.array([5.23, 16.9002, -33.8986]) * 0.0254
                               / 0.45, rtol=1e-12)
    # Femur = |LeftKnee OFFSET| = |(2.49329, -6.85026, 0)| = 7.28990 units = 0.41147 m.
    femur = np.linalg.norm(positions[:, names.index('LeftKnee')]
                           - positions[:, names.index('LeftHip')], axis=-1)
    np.testing.assert_allclose(femur, 0.41147, atol=1e-5)
    # Hips about 0.95 m above toes that touch the floor (Y up).
    toes = positions[:, [names.index('LeftToe'), names.index('RightToe')], 1]
    assert 0.85 < positions[0, 0, 1] - toes[0].min() < 1.05
    assert abs(toes.min()) < 0.05


def test_y_up_becomes_rep103_z_up_by_a_proper_rotation():
    assert y_up_to_z_up(np.array([1.0, 2.0, 3.0])).tolist() == [3.0, 1.0, 2.0]
    basis = y_up_to_z_up(np.eye(3)).T  # columns: images of x, y, z
    assert np.linalg.det(basis) == pytest.approx(1.0)
    motion = read_bvh(CMU / '131_01.bvh')
    root = y_up_to_z_up(bvh_positions(motion, CGSPEED_METRES_PER_UNIT)[0, 0])
    assert root[2] == pytest.approx(16.9002 * CGSPEED_METRES_PER_UNIT)


@pytest.mark.parametrize(('change', 'message'), [
    (('0 0 0 0 0 0 0 0 0\n', ''), 'declares 2 frames but has 1'),
    (('0 0 0 0 0 0 0 0 0\n', '0 0 0 0 0 0 0 0\n'), r'clip.bvh:20: expected 9 channel values'),
    (('Xrotation Yrotation Zrotation', 'Xrotation Yrotation Wrotation'),
     r'clip.bvh:9: unknown channel'),
    (('Frames: 2', 'Frames: two'), r'clip.bvh:17: Frames: must be a non-negative integer'),
    (('0.5 2 3 90', '0.5 x 3 90'), r'clip.bvh:19: non-numeric'),
    (('Frame Time: 0.04', 'Frame Time: 0'), r'clip.bvh:18: Frame Time: must be a positive'),
])
def test_malformed_files_name_the_line(tmp_path, change, message):
    with pytest.raises(BvhFormatError, match=message):
        read_bvh(write(tmp_path, TWO_JOINTS.replace(*change)))


def test_an_unclosed_hierarchy_is_reported(tmp_path):
    text = TWO_JOINTS.replace('    }\n  }\n}\n', '    }\n')
    with pytest.raises(BvhFormatError, match='hierarchy ended'):
        read_bvh(write(tmp_path, text))
