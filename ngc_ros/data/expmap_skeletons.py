"""Kinematic trees of the exp-map datasets and their forward kinematics.

A frame of these datasets is ``3 + 3 J`` numbers: the root position followed
by one exp-map per joint (the root's is the global rotation). Joint ``j``'s
exp-map occupies values ``3 + 3 j`` to ``5 + 3 j``. The trees, bone offsets and
the multiplication order are the motion-prediction literature's:

* H3.6M: the 32-joint ``_some_variables`` table of Martinez et al. 2017
  (``forward_kinematics.py`` of *human-motion-prediction*), offsets in mm.
* CMU (Li et al. 2018): the 38-joint ``_some_variables`` table of
  ``forward_kinematics_cmu.py`` (Li et al.; reused by Mao et al. 2019), whose
  offsets are ASF bone vectors times 70. Mao et al. report distances in this
  scale as millimetres; it is not an exact unit conversion.

FK uses the literature's row-vector convention: a child's position is
``offset @ G_parent + p_parent`` and its global rotation
``R_local @ G_parent``. The root adds the frame's root position to its
(zero) offset. Two documented variants exist in the literature and are *not*
followed: Martinez's ``fkl`` takes the root "position" from the root-rotation
values and swaps the output's y and z axes for plotting; Li's CMU ``fkl``
reads the root position in reversed order. Mao et al. (whose numpy ``fkl``
this matches) fixed the first and dropped the swap; every evaluation zeroes
the root values anyway, so published errors do not depend on this.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ngc_ros.data.rotations import expmap_to_rotmat


class FrameLayoutError(ValueError):
    """Frames do not have the ``3 + 3 J`` values a skeleton expects."""


@dataclass(frozen=True)
class ExpmapSkeleton:
    """A kinematic tree whose joints are listed parents-first.

    ``parents[j]`` is the index of joint ``j``'s parent (-1 for the root) and
    ``offsets[j]`` the bone vector from that parent in the parent's frame.
    """

    name: str
    joint_names: tuple[str, ...]
    parents: tuple[int, ...]
    offsets: np.ndarray = field(repr=False)
    units: str

    def __post_init__(self) -> None:
        n = len(self.joint_names)
        if len(self.parents) != n or self.offsets.shape != (n, 3):
            raise ValueError(f'{self.name}: {n} names, {len(self.parents)} parents and '
                             f'offsets of shape {self.offsets.shape} do not match')
        if self.parents[0] != -1 or any(not 0 <= p < j for j, p in enumerate(self.parents[1:], 1)):
            raise ValueError(f'{self.name}: joints must be listed parents-first from one root')

    @property
    def num_joints(self) -> int:
        """Number of joints ``J``."""
        return len(self.joint_names)

    @property
    def values_per_frame(self) -> int:
        """Values in one frame: root position plus one exp-map per joint."""
        return 3 + 3 * self.num_joints


def _skeleton(name: str, units: str,
              rows: tuple[tuple[str, str | None, tuple[float, float, float]], ...],
              ) -> ExpmapSkeleton:
    """Build a skeleton from ``(joint, parent joint, offset)`` rows listed parents-first."""
    names = tuple(row[0] for row in rows)
    parents = tuple(-1 if parent is None else names.index(parent) for _, parent, _ in rows)
    offsets = np.array([offset for *_, offset in rows], dtype=np.float64)
    offsets.flags.writeable = False
    return ExpmapSkeleton(name, names, parents, offsets, units)


H36M_SKELETON = _skeleton('h36m', 'mm', (
    ('Hips', None, (0.0, 0.0, 0.0)),
    ('RightUpLeg', 'Hips', (-132.948591, 0.0, 0.0)),
    ('RightLeg', 'RightUpLeg', (0.0, -442.894612, 0.0)),
    ('RightFoot', 'RightLeg', (0.0, -454.206447, 0.0)),
    ('RightToeBase', 'RightFoot', (0.0, 0.0, 162.767078)),
    ('RightToeSite', 'RightToeBase', (0.0, 0.0, 74.999437)),
    ('LeftUpLeg', 'Hips', (132.948826, 0.0, 0.0)),
    ('LeftLeg', 'LeftUpLeg', (0.0, -442.894413, 0.0)),
    ('LeftFoot', 'LeftLeg', (0.0, -454.206590, 0.0)),
    ('LeftToeBase', 'LeftFoot', (0.0, 0.0, 162.767426)),
    ('LeftToeSite', 'LeftToeBase', (0.0, 0.0, 74.999948)),
    ('Spine', 'Hips', (0.0, 0.1, 0.0)),
    ('Spine1', 'Spine', (0.0, 233.383263, 0.0)),
    ('Neck', 'Spine1', (0.0, 257.077681, 0.0)),
    ('Head', 'Neck', (0.0, 121.134938, 0.0)),
    ('HeadSite', 'Head', (0.0, 115.002227, 0.0)),
    ('LeftShoulder', 'Spine1', (0.0, 257.077681, 0.0)),
    ('LeftArm', 'LeftShoulder', (0.0, 151.034226, 0.0)),
    ('LeftForeArm', 'LeftArm', (0.0, 278.882773, 0.0)),
    ('LeftHand', 'LeftForeArm', (0.0, 251.733451, 0.0)),
    ('LeftHandThumb', 'LeftHand', (0.0, 0.0, 0.0)),
    ('LeftThumbSite', 'LeftHandThumb', (0.0, 0.0, 99.999627)),
    ('LeftWristEnd', 'LeftHand', (0.0, 100.000188, 0.0)),
    ('LeftWristEndSite', 'LeftWristEnd', (0.0, 0.0, 0.0)),
    ('RightShoulder', 'Spine1', (0.0, 257.077681, 0.0)),
    ('RightArm', 'RightShoulder', (0.0, 151.031437, 0.0)),
    ('RightForeArm', 'RightArm', (0.0, 278.892924, 0.0)),
    ('RightHand', 'RightForeArm', (0.0, 251.728680, 0.0)),
    ('RightHandThumb', 'RightHand', (0.0, 0.0, 0.0)),
    ('RightThumbSite', 'RightHandThumb', (0.0, 0.0, 99.999888)),
    ('RightWristEnd', 'RightHand', (0.0, 137.499922, 0.0)),
    ('RightWristEndSite', 'RightWristEnd', (0.0, 0.0, 0.0)),
))

#: Li et al.'s table lists ASF bone vectors; their FK scales them by this factor.
_CMU_LI_SCALE = 70.0

CMU_LI_SKELETON = _skeleton('cmu_li', 'ASF units x 70 (reported as mm)', tuple(
    (name, parent, tuple(_CMU_LI_SCALE * v for v in offset)) for name, parent, offset in (
        ('Hips', None, (0.0, 0.0, 0.0)),
        ('LHipJoint', 'Hips', (0.0, 0.0, 0.0)),
        ('LeftUpLeg', 'LHipJoint', (1.65674, -1.80282, 0.62477)),
        ('LeftLeg', 'LeftUpLeg', (2.59720, -7.13576, 0.0)),
        ('LeftFoot', 'LeftLeg', (2.49236, -6.84770, 0.0)),
        ('LeftToeBase', 'LeftFoot', (0.19704, -0.54136, 2.14581)),
        ('LeftToeSite', 'LeftToeBase', (0.0, 0.0, 1.11249)),
        ('RHipJoint', 'Hips', (0.0, 0.0, 0.0)),
        ('RightUpLeg', 'RHipJoint', (-1.61070, -1.80282, 0.62476)),
        ('RightLeg', 'RightUpLeg', (-2.59502, -7.12977, 0.0)),
        ('RightFoot', 'RightLeg', (-2.46780, -6.78024, 0.0)),
        ('RightToeBase', 'RightFoot', (-0.23024, -0.63258, 2.13368)),
        ('RightToeSite', 'RightToeBase', (0.0, 0.0, 1.11569)),
        ('LowerBack', 'Hips', (0.0, 0.0, 0.0)),
        ('Spine', 'LowerBack', (0.01961, 2.05450, -0.14112)),
        ('Spine1', 'Spine', (0.01021, 2.06436, -0.05921)),
        ('Neck', 'Spine1', (0.0, 0.0, 0.0)),
        ('Neck1', 'Neck', (0.00713, 1.56711, 0.14968)),
        ('Head', 'Neck1', (0.03429, 1.56041, -0.10006)),
        ('HeadSite', 'Head', (0.01305, 1.62560, -0.05265)),
        ('LeftShoulder', 'Spine1', (0.0, 0.0, 0.0)),
        ('LeftArm', 'LeftShoulder', (3.54205, 0.90436, -0.17364)),
        ('LeftForeArm', 'LeftArm', (4.86513, 0.0, 0.0)),
        ('LeftHand', 'LeftForeArm', (3.35554, 0.0, 0.0)),
        ('LeftFingerBase', 'LeftHand', (0.0, 0.0, 0.0)),
        ('LeftHandIndex1', 'LeftFingerBase', (0.66117, 0.0, 0.0)),
        ('LeftHandIndexSite', 'LeftHandIndex1', (0.53306, 0.0, 0.0)),
        ('LThumb', 'LeftHand', (0.0, 0.0, 0.0)),
        ('LThumbSite', 'LThumb', (0.54120, 0.0, 0.54120)),
        ('RightShoulder', 'Spine1', (0.0, 0.0, 0.0)),
        ('RightArm', 'RightShoulder', (-3.49802, 0.75994, -0.32616)),
        ('RightForeArm', 'RightArm', (-5.02649, 0.0, 0.0)),
        ('RightHand', 'RightForeArm', (-3.36431, 0.0, 0.0)),
        ('RightFingerBase', 'RightHand', (0.0, 0.0, 0.0)),
        ('RightHandIndex1', 'RightFingerBase', (-0.73041, 0.0, 0.0)),
        ('RightHandIndexSite', 'RightHandIndex1', (-0.58887, 0.0, 0.0)),
        ('RThumb', 'RightHand', (0.0, 0.0, 0.0)),
        ('RThumbSite', 'RThumb', (-0.59786, 0.0, 0.59786)),
    )))


def forward_kinematics(skeleton: ExpmapSkeleton, frames: np.ndarray) -> np.ndarray:
    """Joint positions ``(..., J, 3)`` of exp-map frames ``(..., 3 + 3 J)``.

    Positions are in the skeleton's ``units`` and include the frame's root
    position; zero the first six values first to remove global translation
    and rotation, as the evaluation protocols do.
    """
    frames = np.asarray(frames, dtype=np.float64)
    if frames.ndim < 1 or frames.shape[-1] != skeleton.values_per_frame:
        raise FrameLayoutError(
            f'{skeleton.name} frames need {skeleton.values_per_frame} values '
            f'(root position + {skeleton.num_joints} exp-maps), got shape {frames.shape}')
    batch = frames.shape[:-1]
    local = expmap_to_rotmat(frames[..., 3:].reshape(batch + (skeleton.num_joints, 3)))
    positions = np.empty(batch + (skeleton.num_joints, 3))
    global_rot = np.empty(batch + (skeleton.num_joints, 3, 3))
    for j, parent in enumerate(skeleton.parents):
        offset = skeleton.offsets[j]
        if parent < 0:
            positions[..., j, :] = offset + frames[..., :3]
            global_rot[..., j, :, :] = local[..., j, :, :]
        else:
            parent_rot = global_rot[..., parent, :, :]
            positions[..., j, :] = offset @ parent_rot + positions[..., parent, :]
            global_rot[..., j, :, :] = local[..., j, :, :] @ parent_rot
    return positions
