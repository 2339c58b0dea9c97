"""ASF/AMC reading and kinematics: a hand-computed skeleton and the real CMU subjects."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.asf_amc import (
    AmcFormatError,
    AsfFormatError,
    amc_positions,
    read_amc,
    read_asf,
)
from ngc_ros.data.cmu_clips import default_cmu_dir

CMU = default_cmu_dir()
INCH = 0.0254

# Length unit 1 (inches). Bone 'upper' points along +x, length 2, rotates about z.
# Bone 'fore' points along +x, length 1, its local frame is turned Rz(90) by its axis,
# so its rx turns it about the *global* y axis.
ASF = """# hand-written test skeleton
:version 1.10
:name TEST
:units
  mass 1.0
  length 1
  angle deg
:documentation
   two bones
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 1 0 0
     length 2
     axis 0 0 0 XYZ
    dof rz
    limits (-180.0 180.0)
  end
  begin
     id 2
     name fore
     direction 2 0 0
     length 1
     axis 0 0 90 XYZ
    dof rx
    limits (-180.0 180.0)
  end
:hierarchy
  begin
    root upper
    upper fore
  end
"""

AMC = """# hand-written test motion
:FULLY-SPECIFIED
:DEGREES
1
root 0 0 0 0 0 0
upper 90
fore 0
2
root 1 2 3 0 0 90
upper 0
fore 90
"""


def write(tmp_path, asf: str = ASF, amc: str = AMC):
    (tmp_path / 't.asf').write_text(asf)
    (tmp_path / 't_01.amc').write_text(amc)
    return tmp_path / 't.asf', tmp_path / 't_01.amc'


def test_skeleton_fields_are_read(tmp_path):
    skeleton = read_asf(write(tmp_path)[0])
    assert skeleton.name == 'TEST'
    assert skeleton.joint_names == ('root', 'upper', 'fore')
    assert skeleton.parents == (-1, 0, 1)
    assert skeleton.root_order == ('TX', 'TY', 'TZ', 'RX', 'RY', 'RZ')
    fore = skeleton.bones[1]
    assert fore.id == 2 and fore.dof == ('rx',) and fore.length == 1.0
    assert fore.direction.tolist() == [1.0, 0.0, 0.0]  # normalised
    np.testing.assert_allclose(fore.axis_rad, [0, 0, np.pi / 2])
    np.testing.assert_allclose(fore.limits_rad, [(-np.pi, np.pi)])
    assert skeleton.metres_per_unit == INCH


def test_forward_kinematics_by_hand(tmp_path):
    positions = amc_positions(*[f(p) for f, p in zip((read_asf, read_amc), write(tmp_path),
                                                     strict=True)])
    # Frame 1: upper turned Rz(90): (2, 0, 0) -> (0, 2, 0); fore inherits it: + (0, 1, 0).
    np.testing.assert_allclose(positions[0] / INCH, [[0, 0, 0], [0, 2, 0], [0, 3, 0]],
                               atol=1e-12)
    # Frame 2: root at (1, 2, 3) turned Rz(90): upper end = (1, 2, 3) + (0, 2, 0).
    # fore: rx 90 in its frame C = Rz(90) is Rz(90) Rx(90) Rz(-90) = Ry(90); after the
    # parents' Rz(90): fore end = upper end + Rz(90) Ry(90) (1, 0, 0) = + (0, 0, -1).
    np.testing.assert_allclose(positions[1] / INCH, [[1, 2, 3], [1, 4, 3], [1, 4, 2]],
                               atol=1e-12)


def test_real_subject_01_jumps():
    skeleton = read_asf(CMU / '01.asf')
    motion = read_amc(CMU / '01_01.amc')
    assert len(skeleton.bones) == 30
    assert skeleton.length_unit == 0.45
    assert motion.frame_count == 2751
    assert motion.frame_numbers[0] == 1 and motion.frame_numbers[-1] == 2751
    assert motion.values['lfemur'].shape == (2751, 3) and motion.values['ltibia'].shape == (
        2751, 1)
    positions = amc_positions(skeleton, motion)
    names = skeleton.joint_names
    # Frame 1 root TY = 17.8693 units = 17.8693 / 0.45 * 2.54 cm = 1.00863 m.
    assert positions[0, 0, 1] == pytest.approx(17.8693 / 0.45 * INCH)
    # lfemur: length 7.1578 units = 0.40402 m from hip (lhipjoint end) to knee, every frame.
    femur = np.linalg.norm(positions[:, names.index('lfemur')]
                           - positions[:, names.index('lhipjoint')], axis=-1)
    np.testing.assert_allclose(femur, 7.1578 / 0.45 * INCH, rtol=1e-9)
    # Standing height at the first frame: head top over the lower toe, Y up.
    toes = positions[0, [names.index('ltoes'), names.index('rtoes')], 1].min()
    assert 1.55 < positions[0, names.index('head'), 1] - toes < 1.75
    # Forward jumps: the root travels about 3 m along +Z (the subject's forward).
    assert 2.5 < positions[-1, 0, 2] - positions[0, 0, 2] < 3.5


def test_real_subject_11_frame_count():
    motion = read_amc(CMU / '11_01.amc')
    assert motion.frame_count == 597
    assert amc_positions(read_asf(CMU / '11.asf'), motion).shape == (597, 31, 3)


@pytest.mark.parametrize(('change', 'message'), [
    ((':hierarchy', ':hierarchie'), r"t.asf:34: expected one of"),
    (('     length 2\n', ''), r't.asf:16: bone block lacks length'),
    (('    dof rz\n', '    dof rz tx\n'), r"t.asf:22: dof \['tx'\] not supported"),
    (('    upper fore\n', '    upper forearm\n'), r"t.asf:37: hierarchy names unknown bone"),
])
def test_malformed_asf_is_reported_with_its_line(tmp_path, change, message):
    asf_path, _ = write(tmp_path, asf=ASF.replace(*change))
    with pytest.raises(AsfFormatError, match=message):
        read_asf(asf_path)


def test_limits_are_optional_but_must_match_the_dofs(tmp_path):
    asf_path, _ = write(tmp_path, asf=ASF.replace('    limits (-180.0 180.0)\n  end\n:hier',
                                                  '  end\n:hier'))
    assert read_asf(asf_path).bones[1].limits_rad == ()
    asf_path, _ = write(tmp_path, asf=ASF.replace('    limits (-180.0 180.0)\n  end\n:hier',
                                                  '    limits (-1 1)\n (-2 2)\n  end\n:hier'))
    with pytest.raises(AsfFormatError, match=r"t.asf:25: bone 'fore': 2 limits for 1 dofs"):
        read_asf(asf_path)


def test_amc_missing_bone_and_wrong_counts_name_the_line(tmp_path):
    _, amc_path = write(tmp_path, amc=AMC.replace('upper 0\n', ''))
    with pytest.raises(AmcFormatError, match=r"t_01.amc:8: frame 2 lacks bones \['upper'\]"):
        read_amc(amc_path)
    _, amc_path = write(tmp_path, amc=AMC.replace('fore 90', 'fore 90 1'))
    with pytest.raises(AmcFormatError, match=r"t_01.amc:11: bone 'fore' has 2 values"):
        read_amc(amc_path)
    asf_path, amc_path = write(tmp_path, amc=AMC.replace('upper 90', 'upper 90 0').replace(
        'upper 0', 'upper 0 0'))
    with pytest.raises(AmcFormatError, match="gives 2 values for 'upper', its ASF has 1"):
        amc_positions(read_asf(asf_path), read_amc(amc_path))
