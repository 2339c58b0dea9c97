"""The registry of skeleton joint layouts, and the maps between them.

A :class:`Layout` (:mod:`ngc_ros.data.layout_tree`) is a joint tree: joint names in the
order a dataset or tracker stores them and, for each joint, the index of its parent
(``-1`` for the root). The registry :data:`LAYOUTS` holds the layouts of the datasets the
package reads, below, and those of the body trackers of
:mod:`ngc_ros.data.tracker_layouts` (``blazepose-33``, ``zed-34``, ``zed-38``,
``coco-17``, ``openpose-25``, ``kinect-v1-20``, ``openni-15``):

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
    names exactly as in its 3ds Max-friendly files; the other releases' names of the
    same joints are in :mod:`ngc_ros.data.cmu_bvh_names`.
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
    in the SDK documentation (:mod:`ngc_ros.data.k4abt`), as the Azure Kinect ROS
    driver's body-tracking markers carry them (:mod:`msg_adapters.body_tracking`).

Every layout also names its *lateral pairs*: (left, right) joints across the
hips and the shoulders, from which the body's heading is found
(:mod:`ngc_ros.data.body_frame` uses the first pair).

:func:`joint_mapping` builds the map of one layout onto another: each destination joint
copied from a source joint or synthesised as a fixed blend of source joints, as the
built-in table of the pair says (:data:`JOINT_MAPS`: every layout here onto ``ntu-25``),
by equal names otherwise; :func:`remap` applies it to frames
(:mod:`ngc_ros.data.joint_map`).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

from ngc_ros.data.joint_map import JointMap, JointTable, build_joint_map, remap
from ngc_ros.data.k4abt import K4ABT_JOINT_NAMES
from ngc_ros.data.layout_tree import Layout, LayoutError, layout_from_parents, topological_order
from ngc_ros.data.ntu_joint_maps import TO_NTU_25
from ngc_ros.data.tracker_layouts import TRACKER_LAYOUTS

__all__ = ['JOINT_MAPS', 'LAYOUTS', 'JointMap', 'Layout', 'LayoutError', 'get_layout',
           'joint_mapping', 'remap', 'topological_order']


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
_CMU_BVH_31 = layout_from_parents('cmu-bvh-31', _cmu_bvh_joints(end_sites=False), _CMU_BVH_PAIRS)
_CMU_38 = layout_from_parents('cmu-38', _cmu_bvh_joints(end_sites=True), _CMU_BVH_PAIRS)

_ASF_CMU_31 = layout_from_parents('asf-cmu-31', [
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

_NTU_25 = layout_from_parents('ntu-25', [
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
_K4ABT_32 = layout_from_parents('k4abt-32', [(n, _K4ABT_PARENTS[n]) for n in K4ABT_JOINT_NAMES],
                    (('HIP_LEFT', 'HIP_RIGHT'), ('SHOULDER_LEFT', 'SHOULDER_RIGHT')))

#: Every known layout by name.
LAYOUTS: Mapping[str, Layout] = {layout.name: layout for layout in (
    _H36M_32, _H36M_17, _CMU_BVH_31, _CMU_38, _ASF_CMU_31, _NTU_25, _K4ABT_32,
    *TRACKER_LAYOUTS)}


def get_layout(name: str) -> Layout:
    """The registered layout called ``name``; :class:`LayoutError` listing the known ones."""
    try:
        return LAYOUTS[name]
    except KeyError:
        raise LayoutError(f'unknown joint layout {name!r}; known: {", ".join(LAYOUTS)}') from None


#: Built-in joint tables per (source layout, destination layout): destination joint ->
#: source joint or synthesising blend (:mod:`ngc_ros.data.ntu_joint_maps`). Every layout
#: of the registry feeds an ``ntu-25`` model; joints not listed are looked up unchanged.
JOINT_MAPS: Mapping[tuple[str, str], JointTable] = {
    (source, 'ntu-25'): table for source, table in TO_NTU_25.items()}


def joint_mapping(src: Layout, dst: Layout, table: JointTable | None = None) -> JointMap:
    """The map that makes every joint of ``dst`` from frames in ``src``; apply with :func:`remap`.

    ``table`` (destination joint -> source joint or blend) replaces the built-in one,
    :data:`JOINT_MAPS`, of this pair of layouts (``None``: the built-in table, or plain
    name matching for pairs without one). Raises :class:`LayoutError` naming every
    destination joint that cannot be had, even by synthesis.
    """
    if table is None:
        table = JOINT_MAPS.get((src.name, dst.name), {})
    return build_joint_map(src, dst, table)
