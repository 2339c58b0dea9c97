"""Joint layouts: tree structure, agreement with the real files, name mappings."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.asf_amc import read_asf
from ngc_ros.data.bvh import read_bvh
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.k4abt import K4ABT_JOINT_NAMES
from ngc_ros.data.layouts import (
    LAYOUTS,
    Layout,
    LayoutError,
    get_layout,
    joint_mapping,
    remap,
    topological_order,
)

CMU = default_cmu_dir()

NTU_OFFICIAL_ORDER = (
    'SpineBase', 'SpineMid', 'Neck', 'Head', 'ShoulderLeft', 'ElbowLeft', 'WristLeft',
    'HandLeft', 'ShoulderRight', 'ElbowRight', 'WristRight', 'HandRight', 'HipLeft',
    'KneeLeft', 'AnkleLeft', 'FootLeft', 'HipRight', 'KneeRight', 'AnkleRight', 'FootRight',
    'SpineShoulder', 'HandTipLeft', 'ThumbLeft', 'HandTipRight', 'ThumbRight')

#: Kinect for Windows SDK 1.x ``NUI_SKELETON_POSITION_INDEX`` (NuiSensor.h), unprefixed.
KINECT_V1_ORDER = (
    'HIP_CENTER', 'SPINE', 'SHOULDER_CENTER', 'HEAD', 'SHOULDER_LEFT', 'ELBOW_LEFT',
    'WRIST_LEFT', 'HAND_LEFT', 'SHOULDER_RIGHT', 'ELBOW_RIGHT', 'WRIST_RIGHT', 'HAND_RIGHT',
    'HIP_LEFT', 'KNEE_LEFT', 'ANKLE_LEFT', 'FOOT_LEFT', 'HIP_RIGHT', 'KNEE_RIGHT',
    'ANKLE_RIGHT', 'FOOT_RIGHT')
#: NiTE 2 ``nite::JointType`` (NiteEnums.h), without the ``JOINT_`` prefix.
NITE_ORDER = (
    'HEAD', 'NECK', 'LEFT_SHOULDER', 'RIGHT_SHOULDER', 'LEFT_ELBOW', 'RIGHT_ELBOW',
    'LEFT_HAND', 'RIGHT_HAND', 'TORSO', 'LEFT_HIP', 'RIGHT_HIP', 'LEFT_KNEE', 'RIGHT_KNEE',
    'LEFT_FOOT', 'RIGHT_FOOT')


def copied(src: Layout, dst: Layout) -> dict[str, str]:
    """Destination joint -> the source joint its built-in map copies (synthesised left out)."""
    mapping = joint_mapping(src, dst)
    return {dst.joint_names[row]: src.joint_names[column]
            for row, column in zip(mapping.copied_rows, mapping.copied_from, strict=True)}


def parent_name(layout: Layout, joint: str) -> str | None:
    parent = layout.parents[layout.index(joint)]
    return None if parent < 0 else layout.joint_names[parent]


@pytest.mark.parametrize('name', sorted(LAYOUTS))
def test_every_layout_is_one_tree_with_symmetric_adjacency(name):
    layout = get_layout(name)
    edges = layout.edges()
    assert len(edges) == layout.num_joints - 1
    adjacency = layout.adjacency()
    assert adjacency.shape == (layout.num_joints, layout.num_joints)
    assert np.array_equal(adjacency, adjacency.T)
    assert not adjacency.diagonal().any()
    assert adjacency.sum() == 2 * (layout.num_joints - 1)
    for child, parent in edges:
        assert adjacency[child, parent] == 1.0


def test_h36m_32_uses_the_standard_parent_array():
    # Martinez et al. 2017 (forward_kinematics.py), 1-based.
    published = [0, 1, 2, 3, 4, 5, 1, 7, 8, 9, 10, 1, 12, 13, 14, 15, 13, 17, 18, 19, 20, 21,
                 20, 23, 13, 25, 26, 27, 28, 29, 28, 31]
    layout = get_layout('h36m-32')
    assert layout.parents == tuple(p - 1 for p in published)
    assert parent_name(layout, 'LeftForeArm') == 'LeftArm'
    assert parent_name(layout, 'RightUpLeg') == 'Hips'


def test_h36m_17_is_the_videopose3d_subset_with_rewired_shoulders():
    mapping = joint_mapping(get_layout('h36m-32'), get_layout('h36m-17'))
    assert mapping.copied_rows.tolist() == list(range(17)) and mapping.synthesised == ()
    assert mapping.copied_from.tolist() == [0, 1, 2, 3, 6, 7, 8, 12, 13, 14, 15, 17, 18, 19,
                                            25, 26, 27]
    layout = get_layout('h36m-17')
    assert parent_name(layout, 'LeftArm') == 'Neck'
    assert parent_name(layout, 'Spine1') == 'Hips'


def test_ntu_25_follows_the_official_order_and_kinect_bones():
    layout = get_layout('ntu-25')
    assert layout.joint_names == NTU_OFFICIAL_ORDER
    assert parent_name(layout, 'HandTipLeft') == 'HandLeft'
    assert parent_name(layout, 'ThumbRight') == 'WristRight'
    assert parent_name(layout, 'Neck') == 'SpineShoulder'
    assert parent_name(layout, 'SpineShoulder') == 'SpineMid'
    assert parent_name(layout, 'HipRight') == 'SpineBase'
    assert layout.root == 0


def test_cmu_bvh_layouts_match_the_real_bvh_file():
    motion = read_bvh(CMU / '131_01.bvh')
    short, full = get_layout('cmu-bvh-31'), get_layout('cmu-38')
    assert short.joint_names == motion.names()
    assert full.joint_names == motion.names(end_sites=True)
    assert full.parents == motion.parents
    keep = [i for i, end in enumerate(motion.end_sites) if not end]
    assert short.parents == tuple(keep.index(motion.parents[i]) if motion.parents[i] >= 0
                                  else -1 for i in keep)


def test_cmu_38_uses_li_et_al_parent_array():
    # Li et al. 2018 / Mao et al. 2019 (_some_variables_cmu), 1-based.
    published = [0, 1, 2, 3, 4, 5, 6, 1, 8, 9, 10, 11, 12, 1, 14, 15, 16, 17, 18, 19, 16, 21,
                 22, 23, 24, 25, 26, 24, 28, 16, 30, 31, 32, 33, 34, 35, 33, 37]
    assert get_layout('cmu-38').parents == tuple(p - 1 for p in published)


def test_asf_layout_matches_the_real_asf_file():
    skeleton = read_asf(CMU / '01.asf')
    layout = get_layout('asf-cmu-31')
    assert layout.joint_names == skeleton.joint_names
    assert layout.parents == skeleton.parents


def test_k4abt_layout_uses_the_sdk_names_and_hierarchy():
    layout = get_layout('k4abt-32')
    assert layout.joint_names == K4ABT_JOINT_NAMES
    assert parent_name(layout, 'CLAVICLE_LEFT') == 'SPINE_CHEST'
    assert parent_name(layout, 'EAR_RIGHT') == 'HEAD'


def test_kinect_v1_and_nite_layouts_follow_the_sdk_enums_and_sample_bones():
    kinect = get_layout('kinect-v1-20')
    assert kinect.joint_names == KINECT_V1_ORDER and kinect.root == 0
    assert parent_name(kinect, 'HEAD') == 'SHOULDER_CENTER'
    assert parent_name(kinect, 'SHOULDER_RIGHT') == 'SHOULDER_CENTER'
    assert parent_name(kinect, 'HIP_LEFT') == 'HIP_CENTER'
    assert parent_name(kinect, 'FOOT_RIGHT') == 'ANKLE_RIGHT'
    nite = get_layout('openni-15')
    assert nite.joint_names == NITE_ORDER and nite.joint_names[nite.root] == 'TORSO'
    assert parent_name(nite, 'NECK') == 'TORSO' and parent_name(nite, 'HEAD') == 'NECK'
    assert parent_name(nite, 'LEFT_SHOULDER') == 'TORSO'
    assert parent_name(nite, 'RIGHT_FOOT') == 'RIGHT_KNEE'
    assert kinect.lateral_pairs == (('HIP_LEFT', 'HIP_RIGHT'), ('SHOULDER_LEFT', 'SHOULDER_RIGHT'))
    assert nite.lateral_pairs == (('LEFT_HIP', 'RIGHT_HIP'), ('LEFT_SHOULDER', 'RIGHT_SHOULDER'))


def test_cmu_joints_map_onto_ntu_through_the_builtin_aliases():
    ntu = get_layout('ntu-25')
    for source, expected in (
            ('cmu-bvh-31', {'SpineMid': 'Chest', 'HipLeft': 'LeftHip', 'KneeRight': 'RightKnee',
                            'ShoulderLeft': 'LeftShoulder', 'HandTipRight': 'RFingers'}),
            ('cmu-38', {'HandTipRight': 'RFingers_End', 'ThumbLeft': 'LThumb_End'}),
            ('asf-cmu-31', {'SpineMid': 'lowerback', 'KneeLeft': 'lfemur',
                            'WristRight': 'rwrist'})):
        names = copied(get_layout(source), ntu)
        # SpineBase and SpineShoulder are Kinect-like midpoints, not copies.
        assert len(names) == 23 and not {'SpineBase', 'SpineShoulder'} & set(names)
        for ntu_joint, cmu_joint in expected.items():
            assert names[ntu_joint] == cmu_joint


def test_explicit_aliases_replace_the_builtin_table():
    src = Layout('pair', ('a', 'b'), (-1, 0), ())
    dst = Layout('single', ('x', 'b'), (-1, 0), ())
    assert joint_mapping(src, dst, {'x': 'b', 'b': 'a'}).copied_from.tolist() == [1, 0]


def test_a_mapping_error_names_every_joint_without_source():
    with pytest.raises(LayoutError) as error:   # no table for this pair: names must match
        joint_mapping(get_layout('coco-17'), get_layout('k4abt-32'))
    message = str(error.value)
    assert "'coco-17' onto 'k4abt-32'" in message
    assert 'PELVIS' in message and 'EAR_RIGHT' in message


def test_remap_picks_the_mapped_joints():
    src = Layout('four', ('a', 'b', 'c', 'd'), (-1, 0, 1, 2), ())
    dst = Layout('three', ('x', 'y', 'z'), (-1, 0, 1), ())
    frames = np.arange(2 * 4 * 3, dtype=float).reshape(2, 4, 3)
    out = remap(frames, joint_mapping(src, dst, {'x': 'd', 'y': 'a', 'z': 'a'}))
    assert out.shape == (2, 3, 3)
    assert out[1, 0].tolist() == [21.0, 22.0, 23.0]
    assert out[0, 2].tolist() == [0.0, 1.0, 2.0]
    with pytest.raises(LayoutError, match='needs 4 source joints, frames have 3'):
        remap(frames[:, :3], joint_mapping(src, dst, {'x': 'd', 'y': 'a', 'z': 'a'}))


def test_invalid_layouts_are_refused():
    with pytest.raises(LayoutError, match='cycle'):
        Layout('loop', ('a', 'b', 'c'), (-1, 2, 1), ())
    with pytest.raises(LayoutError, match='duplicate'):
        Layout('twice', ('a', 'a'), (-1, 0), ())
    with pytest.raises(LayoutError, match="unknown joint layout 'nope'"):
        get_layout('nope')


def test_topological_order_puts_parents_first():
    order = topological_order(get_layout('ntu-25').parents)
    position = {joint: i for i, joint in enumerate(order)}
    for child, parent in get_layout('ntu-25').edges():
        assert position[parent] < position[child]


def test_an_azure_kinect_tracker_maps_onto_the_ntu_model_layout():
    names = copied(get_layout('k4abt-32'), get_layout('ntu-25'))
    assert names['SpineBase'] == 'PELVIS' and 'SpineShoulder' not in names  # shoulders' midpoint
    assert names['HandTipLeft'] == 'HANDTIP_LEFT' and names['FootRight'] == 'FOOT_RIGHT'
    assert len(set(names.values())) == 24
