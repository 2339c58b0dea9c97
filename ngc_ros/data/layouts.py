"""Skeleton joint layouts as named, immutable data, and mappings between them.

A :class:`Layout` is a joint tree: joint names in the order a dataset stores
them and, for each joint, the index of its parent (``-1`` for the root). The
registry :data:`LAYOUTS` holds the layouts of the datasets the package reads:

``h36m-32``
    The 32 joints of Human3.6M's motion-capture skeleton with its standard
    parent array (as in Martinez et al. 2017 and VideoPose3D). Each BVH-style
    ``Site`` end point is named after its parent with ``_End`` appended.
``h36m-17``
    The common 17-joint subset (VideoPose3D): joints 0, 1, 2, 3, 6, 7, 8, 12,
    13, 14, 15, 17, 18, 19, 25, 26, 27 of ``h36m-32`` under the same names, with
    the shoulders re-parented to ``Neck`` as VideoPose3D does. (VideoPose3D's
    own labels for these are Hip, RHip, RKnee, RFoot, LHip, LKnee, LFoot, Spine,
    Thorax, Neck/Nose, Head, LShoulder, LElbow, LWrist, RShoulder, RElbow,
    RWrist.)
``cmu-bvh-31``
    The 31 joints of the CMU BVH conversions (cgspeed "cmuconvert" release),
    names exactly as in those files.
``cmu-38``
    The 38-joint CMU tree of Li et al. 2018 (used by Mao et al. 2019): the same
    31 joints plus the 7 BVH end sites (toe tips, head top, finger and thumb
    tips), in the BVH file's depth-first order. The parent array is the one
    published with those works.
``asf-cmu-31``
    The CMU ASF/AMC skeleton: ``root`` plus the 30 bones in the order of the
    ASF ``:bonedata`` section. Joint *i > 0* is the *end point* of the bone of
    the same name (so ``lfemur`` is the knee), which is where ASF forward
    kinematics places points.
``ntu-25``
    Kinect v2 / NTU RGB+D, 25 joints in the official order. Parents follow the
    Kinect SDK's bone list (BodyBasics sample): the hand tip hangs from the
    hand and the thumb from the wrist.
``k4abt-32``
    The Azure Kinect Body Tracking SDK skeleton, joint names and hierarchy as
    in the SDK documentation (names shared with :mod:`msg_adapters.k4abt`).

Every layout also names its *lateral pairs*: (left, right) joints across the
hips and the shoulders, from which the body's heading is found
(:mod:`ngc_ros.core.body_frame` uses the first pair).

:func:`joint_mapping` maps one layout onto another by joint names, through a
built-in alias table (:data:`JOINT_ALIASES`) for pairs of layouts whose names
differ, and :func:`remap` applies such a mapping to frames.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ngc_ros.data.k4abt import K4ABT_JOINT_NAMES


class LayoutError(ValueError):
    """A layout definition, layout name or joint mapping is invalid."""


def topological_order(parents: Sequence[int]) -> tuple[int, ...]:
    """Joint indices ordered so that every parent comes before its children.

    Raises :class:`LayoutError` for a parent index out of range or a cycle
    (a joint that is, through its parents, its own ancestor).
    """
    count = len(parents)
    children: list[list[int]] = [[] for _ in range(count)]
    roots = []
    for joint, parent in enumerate(parents):
        if parent == -1:
            roots.append(joint)
        elif 0 <= parent < count and parent != joint:
            children[parent].append(joint)
        else:
            raise LayoutError(f'joint {joint} has invalid parent index {parent}')
    order: list[int] = []
    stack = list(reversed(roots))
    while stack:
        joint = stack.pop()
        order.append(joint)
        stack.extend(reversed(children[joint]))
    if len(order) != count:
        unreachable = sorted(set(range(count)) - set(order))
        raise LayoutError(f'joints {unreachable} are not connected to a root (cycle)')
    return tuple(order)


@dataclass(frozen=True)
class Layout:
    """A named joint tree: ``parents[i]`` is the index of joint *i*'s parent, -1 for a root.

    ``lateral_pairs`` are (left, right) joint names across the hips and the
    shoulders, used to find which way the body faces.
    """

    name: str
    joint_names: tuple[str, ...]
    parents: tuple[int, ...]
    lateral_pairs: tuple[tuple[str, str], ...]

    def __post_init__(self) -> None:
        if len(self.joint_names) != len(self.parents):
            raise LayoutError(f'layout {self.name!r}: {len(self.joint_names)} names but '
                              f'{len(self.parents)} parents')
        duplicates = sorted({n for n in self.joint_names if self.joint_names.count(n) > 1})
        if duplicates:
            raise LayoutError(f'layout {self.name!r}: duplicate joint names {duplicates}')
        try:
            topological_order(self.parents)
        except LayoutError as error:
            raise LayoutError(f'layout {self.name!r}: {error}') from None
        unknown = [n for pair in self.lateral_pairs for n in pair if n not in self.joint_names]
        if unknown:
            raise LayoutError(f'layout {self.name!r}: lateral pair joints {unknown} unknown')

    @property
    def num_joints(self) -> int:
        """Number of joints N."""
        return len(self.joint_names)

    @property
    def root(self) -> int:
        """Index of the (first) root joint."""
        return self.parents.index(-1)

    def index(self, joint_name: str) -> int:
        """Index of a joint by name; :class:`LayoutError` naming the layout if absent."""
        try:
            return self.joint_names.index(joint_name)
        except ValueError:
            raise LayoutError(f'layout {self.name!r} has no joint {joint_name!r}') from None

    def edges(self) -> tuple[tuple[int, int], ...]:
        """The bones as (child, parent) index pairs, in joint order."""
        return tuple((child, parent) for child, parent in enumerate(self.parents) if parent >= 0)

    def adjacency(self) -> np.ndarray:
        """Symmetric N x N 0/1 matrix (float64) of the bones, zero diagonal."""
        matrix = np.zeros((self.num_joints, self.num_joints))
        for child, parent in self.edges():
            matrix[child, parent] = matrix[parent, child] = 1.0
        return matrix


def _layout(name: str, joints: Sequence[tuple[str, str | None]],
            lateral_pairs: tuple[tuple[str, str], ...]) -> Layout:
    """Build a layout from (joint, parent name or None) pairs, in storage order."""
    names = tuple(joint for joint, _ in joints)
    parents = tuple(-1 if parent is None else names.index(parent) for _, parent in joints)
    return Layout(name, names, parents, lateral_pairs)


def _subset(name: str, source: Layout, indices: Sequence[int],
            parents: Sequence[int]) -> Layout:
    """A layout made of some joints of ``source`` (same names) with a new parent array."""
    names = tuple(source.joint_names[i] for i in indices)
    pairs = tuple(p for p in source.lateral_pairs if p[0] in names and p[1] in names)
    return Layout(name, names, tuple(parents), pairs)


_H36M_32 = Layout(
    'h36m-32',
    ('Hips', 'RightUpLeg', 'RightLeg', 'RightFoot', 'RightToeBase', 'RightToeBase_End',
     'LeftUpLeg', 'LeftLeg', 'LeftFoot', 'LeftToeBase', 'LeftToeBase_End',
     'Spine', 'Spine1', 'Neck', 'Head', 'Head_End',
     'LeftShoulder', 'LeftArm', 'LeftForeArm', 'LeftHand', 'LeftHandThumb',
     'LeftHandThumb_End', 'L_Wrist_End', 'L_Wrist_End_End',
     'RightShoulder', 'RightArm', 'RightForeArm', 'RightHand', 'RightHandThumb',
     'RightHandThumb_End', 'R_Wrist_End', 'R_Wrist_End_End'),
    (-1, 0, 1, 2, 3, 4, 0, 6, 7, 8, 9, 0, 11, 12, 13, 14, 12, 16, 17, 18, 19, 20, 19, 22,
     12, 24, 25, 26, 27, 28, 27, 30),
    (('LeftUpLeg', 'RightUpLeg'), ('LeftArm', 'RightArm')),
)

_H36M_17 = _subset('h36m-17', _H36M_32,
                   (0, 1, 2, 3, 6, 7, 8, 12, 13, 14, 15, 17, 18, 19, 25, 26, 27),
                   (-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 9, 8, 11, 12, 8, 14, 15))


def _cmu_bvh_joints(end_sites: bool) -> list[tuple[str, str | None]]:
    """(joint, parent) pairs of the CMU BVH tree in file order, optionally with end sites."""
    chains: list[tuple[str, tuple[str, ...]]] = [
        ('Hips', ('LHipJoint', 'LeftHip', 'LeftKnee', 'LeftAnkle', 'LeftToe', 'LeftToe_End')),
        ('Hips', ('RHipJoint', 'RightHip', 'RightKnee', 'RightAnkle', 'RightToe',
                  'RightToe_End')),
        ('Hips', ('lowerback', 'Chest', 'Chest2', 'lowerneck', 'Neck', 'Head', 'Head_End')),
        ('Chest2', ('LeftCollar', 'LeftShoulder', 'LeftElbow', 'LeftWrist', 'lhand',
                    'LFingers', 'LFingers_End')),
        ('LeftWrist', ('LThumb', 'LThumb_End')),
        ('Chest2', ('RightCollar', 'RightShoulder', 'RightElbow', 'RightWrist', 'rhand',
                    'RFingers', 'RFingers_End')),
        ('RightWrist', ('RThumb', 'RThumb_End')),
    ]
    joints: list[tuple[str, str | None]] = [('Hips', None)]
    for start, chain in chains:
        parent = start
        for joint in chain:
            if end_sites or not joint.endswith('_End'):
                joints.append((joint, parent))
            parent = joint
    return joints


_CMU_BVH_PAIRS = (('LeftHip', 'RightHip'), ('LeftShoulder', 'RightShoulder'))
_CMU_BVH_31 = _layout('cmu-bvh-31', _cmu_bvh_joints(end_sites=False), _CMU_BVH_PAIRS)
_CMU_38 = _layout('cmu-38', _cmu_bvh_joints(end_sites=True), _CMU_BVH_PAIRS)

_ASF_CMU_31 = _layout('asf-cmu-31', [
    ('root', None),
    ('lhipjoint', 'root'), ('lfemur', 'lhipjoint'), ('ltibia', 'lfemur'), ('lfoot', 'ltibia'),
    ('ltoes', 'lfoot'),
    ('rhipjoint', 'root'), ('rfemur', 'rhipjoint'), ('rtibia', 'rfemur'), ('rfoot', 'rtibia'),
    ('rtoes', 'rfoot'),
    ('lowerback', 'root'), ('upperback', 'lowerback'), ('thorax', 'upperback'),
    ('lowerneck', 'thorax'), ('upperneck', 'lowerneck'), ('head', 'upperneck'),
    ('lclavicle', 'thorax'), ('lhumerus', 'lclavicle'), ('lradius', 'lhumerus'),
    ('lwrist', 'lradius'), ('lhand', 'lwrist'), ('lfingers', 'lhand'), ('lthumb', 'lwrist'),
    ('rclavicle', 'thorax'), ('rhumerus', 'rclavicle'), ('rradius', 'rhumerus'),
    ('rwrist', 'rradius'), ('rhand', 'rwrist'), ('rfingers', 'rhand'), ('rthumb', 'rwrist'),
], (('lhipjoint', 'rhipjoint'), ('lclavicle', 'rclavicle')))

_NTU_25 = _layout('ntu-25', [
    ('SpineBase', None), ('SpineMid', 'SpineBase'), ('Neck', 'SpineShoulder'),
    ('Head', 'Neck'),
    ('ShoulderLeft', 'SpineShoulder'), ('ElbowLeft', 'ShoulderLeft'),
    ('WristLeft', 'ElbowLeft'), ('HandLeft', 'WristLeft'),
    ('ShoulderRight', 'SpineShoulder'), ('ElbowRight', 'ShoulderRight'),
    ('WristRight', 'ElbowRight'), ('HandRight', 'WristRight'),
    ('HipLeft', 'SpineBase'), ('KneeLeft', 'HipLeft'), ('AnkleLeft', 'KneeLeft'),
    ('FootLeft', 'AnkleLeft'),
    ('HipRight', 'SpineBase'), ('KneeRight', 'HipRight'), ('AnkleRight', 'KneeRight'),
    ('FootRight', 'AnkleRight'),
    ('SpineShoulder', 'SpineMid'),
    ('HandTipLeft', 'HandLeft'), ('ThumbLeft', 'WristLeft'),
    ('HandTipRight', 'HandRight'), ('ThumbRight', 'WristRight'),
], (('HipLeft', 'HipRight'), ('ShoulderLeft', 'ShoulderRight')))

_K4ABT_PARENTS = {
    'PELVIS': None, 'SPINE_NAVEL': 'PELVIS', 'SPINE_CHEST': 'SPINE_NAVEL',
    'NECK': 'SPINE_CHEST',
    'CLAVICLE_LEFT': 'SPINE_CHEST', 'SHOULDER_LEFT': 'CLAVICLE_LEFT',
    'ELBOW_LEFT': 'SHOULDER_LEFT', 'WRIST_LEFT': 'ELBOW_LEFT', 'HAND_LEFT': 'WRIST_LEFT',
    'HANDTIP_LEFT': 'HAND_LEFT', 'THUMB_LEFT': 'WRIST_LEFT',
    'CLAVICLE_RIGHT': 'SPINE_CHEST', 'SHOULDER_RIGHT': 'CLAVICLE_RIGHT',
    'ELBOW_RIGHT': 'SHOULDER_RIGHT', 'WRIST_RIGHT': 'ELBOW_RIGHT', 'HAND_RIGHT': 'WRIST_RIGHT',
    'HANDTIP_RIGHT': 'HAND_RIGHT', 'THUMB_RIGHT': 'WRIST_RIGHT',
    'HIP_LEFT': 'PELVIS', 'KNEE_LEFT': 'HIP_LEFT', 'ANKLE_LEFT': 'KNEE_LEFT',
    'FOOT_LEFT': 'ANKLE_LEFT',
    'HIP_RIGHT': 'PELVIS', 'KNEE_RIGHT': 'HIP_RIGHT', 'ANKLE_RIGHT': 'KNEE_RIGHT',
    'FOOT_RIGHT': 'ANKLE_RIGHT',
    'HEAD': 'NECK', 'NOSE': 'HEAD', 'EYE_LEFT': 'HEAD', 'EAR_LEFT': 'HEAD',
    'EYE_RIGHT': 'HEAD', 'EAR_RIGHT': 'HEAD',
}
_K4ABT_32 = _layout('k4abt-32', [(n, _K4ABT_PARENTS[n]) for n in K4ABT_JOINT_NAMES],
                    (('HIP_LEFT', 'HIP_RIGHT'), ('SHOULDER_LEFT', 'SHOULDER_RIGHT')))

#: Every known layout by name.
LAYOUTS: Mapping[str, Layout] = {layout.name: layout for layout in (
    _H36M_32, _H36M_17, _CMU_BVH_31, _CMU_38, _ASF_CMU_31, _NTU_25, _K4ABT_32)}


def get_layout(name: str) -> Layout:
    """The registered layout called ``name``; :class:`LayoutError` listing the known ones."""
    try:
        return LAYOUTS[name]
    except KeyError:
        raise LayoutError(f'unknown joint layout {name!r}; known: {", ".join(LAYOUTS)}') from None


# NTU-25 joint <- CMU BVH joint. Exact anatomical matches except: SpineMid <-
# Chest (the vertebra about halfway up the back); SpineShoulder <- Chest2 (the
# top of the spine, where the collar bones start, ~8 cm below the shoulder
# line); Neck <- Neck (end of the lower neck); Head <- Head (base of the skull;
# the 31-joint tree has no head centre); HandLeft <- LFingers (end of the hand
# bone, the knuckles); HandTipLeft <- LFingers too (the finger tips are an end
# site, 3 cm further); ThumbLeft <- LThumb (the thumb's base, at the wrist).
_BVH_TO_NTU = {
    'SpineBase': 'Hips', 'SpineMid': 'Chest', 'SpineShoulder': 'Chest2', 'Neck': 'Neck',
    'Head': 'Head',
    'ShoulderLeft': 'LeftShoulder', 'ElbowLeft': 'LeftElbow', 'WristLeft': 'LeftWrist',
    'HandLeft': 'LFingers', 'HandTipLeft': 'LFingers', 'ThumbLeft': 'LThumb',
    'ShoulderRight': 'RightShoulder', 'ElbowRight': 'RightElbow', 'WristRight': 'RightWrist',
    'HandRight': 'RFingers', 'HandTipRight': 'RFingers', 'ThumbRight': 'RThumb',
    'HipLeft': 'LeftHip', 'KneeLeft': 'LeftKnee', 'AnkleLeft': 'LeftAnkle',
    'FootLeft': 'LeftToe',
    'HipRight': 'RightHip', 'KneeRight': 'RightKnee', 'AnkleRight': 'RightAnkle',
    'FootRight': 'RightToe',
}

# The 38-joint tree has the finger and thumb tips: use them.
_CMU_38_TO_NTU = {**_BVH_TO_NTU, 'HandTipLeft': 'LFingers_End', 'ThumbLeft': 'LThumb_End',
                  'HandTipRight': 'RFingers_End', 'ThumbRight': 'RThumb_End'}

# NTU-25 joint <- end point of a CMU ASF bone. The spine and head use the same
# points as the BVH table (lowerback end ~ Chest, thorax end ~ Chest2, lowerneck
# end ~ Neck, upperneck end ~ Head); the ASF tree has wrist, hand, finger-tip
# and thumb-tip points, which map exactly.
_ASF_TO_NTU = {
    'SpineBase': 'root', 'SpineMid': 'lowerback', 'SpineShoulder': 'thorax',
    'Neck': 'lowerneck', 'Head': 'upperneck',
    'ShoulderLeft': 'lclavicle', 'ElbowLeft': 'lhumerus', 'WristLeft': 'lwrist',
    'HandLeft': 'lhand', 'HandTipLeft': 'lfingers', 'ThumbLeft': 'lthumb',
    'ShoulderRight': 'rclavicle', 'ElbowRight': 'rhumerus', 'WristRight': 'rwrist',
    'HandRight': 'rhand', 'HandTipRight': 'rfingers', 'ThumbRight': 'rthumb',
    'HipLeft': 'lhipjoint', 'KneeLeft': 'lfemur', 'AnkleLeft': 'ltibia', 'FootLeft': 'lfoot',
    'HipRight': 'rhipjoint', 'KneeRight': 'rfemur', 'AnkleRight': 'rtibia',
    'FootRight': 'rfoot',
}

# NTU-25 joint <- Azure Kinect (K4ABT) joint: the Kinect v2 and K4ABT skeletons
# name the same anatomical points; SpineShoulder <- SPINE_CHEST (K4ABT has no
# joint at the shoulder line's centre; the chest joint is ~10 cm below it).
_K4ABT_TO_NTU = {
    'SpineBase': 'PELVIS', 'SpineMid': 'SPINE_NAVEL', 'SpineShoulder': 'SPINE_CHEST',
    'Neck': 'NECK', 'Head': 'HEAD',
    **{f'{part}{side.title()}': f'{joint}_{side.upper()}'
       for side in ('left', 'right')
       for part, joint in (('Shoulder', 'SHOULDER'), ('Elbow', 'ELBOW'), ('Wrist', 'WRIST'),
                           ('Hand', 'HAND'), ('HandTip', 'HANDTIP'), ('Thumb', 'THUMB'),
                           ('Hip', 'HIP'), ('Knee', 'KNEE'), ('Ankle', 'ANKLE'),
                           ('Foot', 'FOOT'))},
}

#: Built-in aliases per (source layout, destination layout): destination joint
#: name -> source joint name. Names not listed are looked up unchanged.
JOINT_ALIASES: Mapping[tuple[str, str], Mapping[str, str]] = {
    ('cmu-bvh-31', 'ntu-25'): _BVH_TO_NTU,
    ('cmu-38', 'ntu-25'): _CMU_38_TO_NTU,
    ('asf-cmu-31', 'ntu-25'): _ASF_TO_NTU,
    ('k4abt-32', 'ntu-25'): _K4ABT_TO_NTU,
}


def joint_mapping(src: Layout, dst: Layout,
                  aliases: Mapping[str, str] | None = None) -> np.ndarray:
    """Index into ``src`` for each joint of ``dst`` (int64 array of length ``dst.num_joints``).

    Each destination joint is looked up in ``src`` under ``aliases[name]`` if
    given, else under its own name. ``aliases=None`` uses the built-in table
    :data:`JOINT_ALIASES` for this pair of layouts (or no aliases). Raises
    :class:`LayoutError` naming every destination joint without a source.
    """
    if aliases is None:
        aliases = JOINT_ALIASES.get((src.name, dst.name), {})
    sources = [aliases.get(name, name) for name in dst.joint_names]
    missing = [f'{name} (as {source!r})' if source != name else name
               for name, source in zip(dst.joint_names, sources, strict=True)
               if source not in src.joint_names]
    if missing:
        raise LayoutError(f'cannot map layout {src.name!r} onto {dst.name!r}: no source for '
                          f'{", ".join(missing)}')
    return np.array([src.joint_names.index(source) for source in sources], dtype=np.int64)


def remap(frames: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Frames ``(..., M, 3)`` in the source layout -> ``(..., N, 3)`` in the destination one.

    ``indices`` comes from :func:`joint_mapping`; the result is a new array.
    """
    frames = np.asarray(frames)
    if frames.ndim < 2 or frames.shape[-1] != 3:
        raise LayoutError(f'frames must have shape (..., joints, 3), got {frames.shape}')
    if indices.size and indices.max() >= frames.shape[-2]:
        raise LayoutError(f'mapping needs {indices.max() + 1} source joints, frames have '
                          f'{frames.shape[-2]}')
    return frames[..., indices, :].copy()
