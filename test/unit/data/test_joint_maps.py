"""Joint maps onto the NTU-25 model layout, checked joint by joint from the published orders.

For every layout a frame of random, known joint positions is written in the tracker's
published joint order, mapped, and every NTU-25 joint compared with what this file
expects: a copy of joint *i* or the blend ``sum w_i p_i``, written here by *published
index* (not by the names the implementation uses), so that a wrong joint order, a wrong
name or a wrong weight each fails.
"""
from __future__ import annotations

import re

import numpy as np
import pytest
from bag_helpers import REPO

from ngc_ros.data.joint_map import Blend, beyond, blend_of, build_joint_map, mean_of
from ngc_ros.data.layout_tree import Layout, LayoutError
from ngc_ros.data.layouts import LAYOUTS, get_layout, joint_mapping, remap
from ngc_ros.data.ntu_joint_maps import COCO_17

NTU = get_layout('ntu-25')
Weights = dict[int, float]


def copy(index: int) -> Weights:
    return {index: 1.0}


def mid(*indices: int) -> Weights:
    return {i: 1.0 / len(indices) for i in indices}


def past(base: int, end: int, fraction: float) -> Weights:
    """``fraction`` of the bone base -> end beyond end."""
    return {end: 1.0 + fraction, base: -fraction}


NTU_PART = {'shoulder': 'Shoulder', 'elbow': 'Elbow', 'wrist': 'Wrist', 'hand': 'Hand',
            'handtip': 'HandTip', 'thumb': 'Thumb', 'hip': 'Hip', 'knee': 'Knee',
            'ankle': 'Ankle', 'foot': 'Foot'}


def arms_and_legs(side: str, **joints: int) -> dict[str, Weights]:
    """Copies: ``shoulder=5`` -> ShoulderLeft is a copy of published joint 5."""
    return {f'{NTU_PART[part]}{side}': copy(index) for part, index in joints.items()}


def forearm_hands(side: str, elbow: int, wrist: int) -> dict[str, Weights]:
    return {f'Hand{side}': past(elbow, wrist, 0.3), f'HandTip{side}': past(elbow, wrist, 0.75),
            f'Thumb{side}': past(elbow, wrist, 0.4)}


def no_spine(hips: tuple[int, int], shoulders: tuple[int, int],
             ears: tuple[int, int]) -> dict[str, Weights]:
    return {'SpineBase': mid(*hips), 'SpineShoulder': mid(*shoulders),
            'SpineMid': mid(*hips, *shoulders), 'Head': mid(*ears),
            'Neck': mid(*shoulders, *ears)}


def kinect_like() -> dict[str, Weights]:
    """K4ABT and ZED BODY_34 number the first 27 joints alike (SDK enums); SpineShoulder
    on the shoulder line, the shoulders' midpoint (their chest joint 2 lies below it)."""
    spec = {'SpineBase': copy(0), 'SpineMid': copy(1), 'SpineShoulder': mid(5, 12),
            'Neck': copy(3), 'Head': copy(26)}
    for side, first, leg in (('Left', 5, 18), ('Right', 12, 22)):
        spec |= arms_and_legs(side, shoulder=first, elbow=first + 1, wrist=first + 2,
                              hand=first + 3, handtip=first + 4, thumb=first + 5, hip=leg,
                              knee=leg + 1, ankle=leg + 2, foot=leg + 3)
    return spec


def h36m_common(arm: dict[str, tuple[int, int, int]],
                leg: dict[str, tuple[int, int, int]], spine: int) -> dict[str, Weights]:
    """Hips 0; ``spine`` = the release's Spine1, then thorax, neck/nose, head top."""
    spec = {'SpineBase': copy(0), 'SpineMid': copy(spine), 'SpineShoulder': copy(spine + 1),
            'Neck': mid(spine + 1, spine + 2), 'Head': mid(spine + 2, spine + 3)}
    for side in ('Left', 'Right'):
        shoulder, elbow, wrist = arm[side]
        hip, knee, ankle = leg[side]
        spec |= arms_and_legs(side, shoulder=shoulder, elbow=elbow, wrist=wrist, hip=hip,
                              knee=knee, ankle=ankle)
    return spec


def expected_h36m_32() -> dict[str, Weights]:
    arm = {'Left': (17, 18, 19), 'Right': (25, 26, 27)}
    spec = h36m_common(arm, {'Left': (6, 7, 8), 'Right': (1, 2, 3)}, spine=12)
    # Hand bone ends 22 / 30 (100.000188 / 137.499922 mm from the wrist in Martinez et
    # al.'s offsets), thumb ends 21 / 29, toe bases 9 / 4; finger tips 180 mm out.
    for side, wrist, end, bone, thumb, toe in (('Left', 19, 22, 100.000188, 21, 9),
                                               ('Right', 27, 30, 137.499922, 29, 4)):
        spec |= {f'Hand{side}': copy(end), f'Thumb{side}': copy(thumb),
                 f'Foot{side}': copy(toe), f'HandTip{side}': past(wrist, end, 180.0 / bone - 1)}
    return spec


def expected_h36m_17() -> dict[str, Weights]:
    spec = h36m_common({'Left': (11, 12, 13), 'Right': (14, 15, 16)},
                       {'Left': (4, 5, 6), 'Right': (1, 2, 3)}, spine=7)
    for side, elbow, wrist, ankle in (('Left', 12, 13, 6), ('Right', 15, 16, 3)):
        spec |= forearm_hands(side, elbow, wrist) | {f'Foot{side}': copy(ankle)}
    return spec


def expected_blazepose_33() -> dict[str, Weights]:
    spec = no_spine(hips=(23, 24), shoulders=(11, 12), ears=(7, 8))
    for side, offset in (('Left', 0), ('Right', 1)):
        wrist, pinky, index = 15 + offset, 17 + offset, 19 + offset
        spec |= arms_and_legs(side, shoulder=11 + offset, elbow=13 + offset, wrist=wrist,
                              thumb=21 + offset, hip=23 + offset, knee=25 + offset,
                              ankle=27 + offset, foot=31 + offset)
        spec[f'Hand{side}'] = {wrist: 0.5, index: 0.25, pinky: 0.25}
        spec[f'HandTip{side}'] = {index: 0.875, pinky: 0.875, wrist: -0.75}
    return spec


def expected_zed_38() -> dict[str, Weights]:
    spec = {'SpineBase': copy(0), 'SpineMid': copy(2), 'SpineShoulder': mid(12, 13),
            'Neck': copy(4), 'Head': mid(8, 9)}
    for side, o in (('Left', 0), ('Right', 1)):
        spec |= arms_and_legs(side, shoulder=12 + o, elbow=14 + o, wrist=16 + o, hip=18 + o,
                              knee=20 + o, ankle=22 + o, handtip=34 + o, thumb=30 + o)
        spec[f'Hand{side}'] = {16 + o: 0.5, 32 + o: 0.25, 36 + o: 0.25}
        spec[f'Foot{side}'] = mid(24 + o, 26 + o)
    return spec


def expected_coco_17() -> dict[str, Weights]:
    spec = no_spine(hips=(11, 12), shoulders=(5, 6), ears=(3, 4))
    for side, o in (('Left', 0), ('Right', 1)):
        spec |= arms_and_legs(side, shoulder=5 + o, elbow=7 + o, wrist=9 + o, hip=11 + o,
                              knee=13 + o, ankle=15 + o)
        spec |= forearm_hands(side, 7 + o, 9 + o) | {f'Foot{side}': copy(15 + o)}
    return spec


def expected_openpose_25() -> dict[str, Weights]:
    spec = {'SpineBase': copy(8), 'SpineShoulder': copy(1), 'SpineMid': mid(1, 8),
            'Head': mid(17, 18), 'Neck': {1: 0.5, 17: 0.25, 18: 0.25}}
    for side, arm, leg, toes in (('Left', 5, 12, 19), ('Right', 2, 9, 22)):
        spec |= arms_and_legs(side, shoulder=arm, elbow=arm + 1, wrist=arm + 2, hip=leg,
                              knee=leg + 1, ankle=leg + 2)
        spec |= forearm_hands(side, arm + 1, arm + 2) | {f'Foot{side}': mid(toes, toes + 1)}
    return spec


def expected_kinect_v1_20() -> dict[str, Weights]:
    """``NUI_SKELETON_POSITION_INDEX``: hip centre 0, spine 1, shoulder centre 2, head 3, then
    per side shoulder, elbow, wrist, hand (left 4, right 8) and hip, knee, ankle, foot (left
    12, right 16). Neck a third of the way from the shoulder centre to the head (Kinect v2's
    Neck on the real recordings); finger tips 2.5 and thumb tips 4/3 wrist -> hand bones
    from the wrist (palm 0.3, finger tips 0.75, thumb tip 0.4 forearms past the wrist)."""
    spec = {'SpineBase': copy(0), 'SpineMid': copy(1), 'SpineShoulder': copy(2),
            'Head': copy(3), 'Neck': {2: 2 / 3, 3: 1 / 3}}
    for side, arm, leg in (('Left', 4, 12), ('Right', 8, 16)):
        spec |= arms_and_legs(side, shoulder=arm, elbow=arm + 1, wrist=arm + 2, hand=arm + 3,
                              hip=leg, knee=leg + 1, ankle=leg + 2, foot=leg + 3)
        spec |= {f'HandTip{side}': past(arm + 2, arm + 3, 1.5),
                 f'Thumb{side}': past(arm + 2, arm + 3, 1 / 3)}
    return spec


def expected_openni_15() -> dict[str, Weights]:
    """``nite::JointType``: head 0, neck 1, shoulders 2/3, elbows 4/5, hands 6/7, torso 8,
    hips 9/10, knees 11/12, feet 13/14 (left, right). The neck is the top of the sternum
    and the Kinect v2 Neck a third of the way from it to the head; the hand is the palm, 0.3
    of a forearm past the wrist, so elbow -> palm is 1.3 forearms: the wrist 0.3/1.3 of it
    short of the palm, finger tips (0.75 - 0.3)/1.3 and thumb tips (0.4 - 0.3)/1.3 of it past
    the palm; the foot is the ankle and stands in for the foot."""
    spec = {'SpineBase': mid(9, 10), 'SpineMid': copy(8), 'SpineShoulder': copy(1),
            'Head': copy(0), 'Neck': {1: 2 / 3, 0: 1 / 3}}
    for side, o in (('Left', 0), ('Right', 1)):
        elbow, hand, foot = 4 + o, 6 + o, 13 + o
        spec |= arms_and_legs(side, shoulder=2 + o, elbow=elbow, hand=hand, hip=9 + o,
                              knee=11 + o, ankle=foot, foot=foot)
        spec |= {f'Wrist{side}': {elbow: 0.3 / 1.3, hand: 1 / 1.3},
                 f'HandTip{side}': past(elbow, hand, 0.45 / 1.3),
                 f'Thumb{side}': past(elbow, hand, 0.1 / 1.3)}
    return spec


def cmu(spine: tuple[int, ...], sides: dict[str, tuple[int, ...]]) -> dict[str, Weights]:
    """spine = mid, neck, head (copies); per side shoulder, elbow, wrist, hand, hand tip,
    thumb, hip, knee, ankle, foot (published indices, copies); SpineBase and SpineShoulder
    Kinect-like, the midpoints of the hips and of the shoulders."""
    spec = dict(zip(('SpineMid', 'Neck', 'Head'), map(copy, spine), strict=True))
    for side, indices in sides.items():
        spec |= arms_and_legs(side, **dict(zip(NTU_PART, (
            indices[0], indices[1], indices[2], indices[3], indices[4], indices[5],
            indices[6], indices[7], indices[8], indices[9]), strict=True)))
    left, right = sides['Left'], sides['Right']
    return spec | {'SpineBase': mid(left[6], right[6]), 'SpineShoulder': mid(left[0], right[0])}


# NTU part order of NTU_PART: shoulder, elbow, wrist, hand, hand tip, thumb, hip, knee,
# ankle, foot. CMU BVH (cgspeed) file order: Hips, then per leg hip joint, hip, knee, ankle,
# toe; spine lowerback, Chest, Chest2, lowerneck, Neck, Head; per arm collar, shoulder,
# elbow, wrist, hand, fingers, thumb (cmu-38 adds the end sites after their joints).
CMU_BVH_31 = cmu((12, 15, 16), {'Left': (18, 19, 20, 22, 22, 23, 2, 3, 4, 5),
                                       'Right': (25, 26, 27, 29, 29, 30, 7, 8, 9, 10)})
CMU_38 = cmu((14, 17, 18), {'Left': (21, 22, 23, 25, 26, 28, 2, 3, 4, 5),
                                   'Right': (30, 31, 32, 34, 35, 37, 8, 9, 10, 11)})
# ASF :bonedata order; a point is its bone's end (lhumerus ends at the elbow).
ASF_CMU_31 = cmu((11, 14, 15), {'Left': (17, 18, 20, 21, 22, 23, 1, 2, 3, 4),
                                       'Right': (24, 25, 27, 28, 29, 30, 6, 7, 8, 9)})


EXPECTED = {
    'ntu-25': {name: copy(i) for i, name in enumerate(NTU.joint_names)},
    'k4abt-32': kinect_like(), 'zed-34': kinect_like(), 'zed-38': expected_zed_38(),
    'blazepose-33': expected_blazepose_33(), 'coco-17': expected_coco_17(),
    'openpose-25': expected_openpose_25(), 'h36m-32': expected_h36m_32(),
    'h36m-17': expected_h36m_17(), 'cmu-bvh-31': CMU_BVH_31, 'cmu-38': CMU_38,
    'asf-cmu-31': ASF_CMU_31, 'kinect-v1-20': expected_kinect_v1_20(),
    'openni-15': expected_openni_15(),
}

#: The NTU joints each layout synthesises (a blend, or a stand-in for a point it lacks).
SYNTHESISED = {
    'h36m-32': {'Neck', 'Head', 'HandTipLeft', 'HandTipRight'},
    'h36m-17': {'Neck', 'Head', 'HandLeft', 'HandRight', 'HandTipLeft', 'HandTipRight',
                'ThumbLeft', 'ThumbRight', 'FootLeft', 'FootRight'},
    'zed-38': {'SpineShoulder', 'Head', 'HandLeft', 'HandRight', 'FootLeft', 'FootRight'},
    **{name: {'SpineShoulder'} for name in ('k4abt-32', 'zed-34')},
    **{name: {'SpineBase', 'SpineShoulder'} for name in ('cmu-bvh-31', 'cmu-38', 'asf-cmu-31')},
    'blazepose-33': {'SpineBase', 'SpineMid', 'SpineShoulder', 'Neck', 'Head', 'HandLeft',
                     'HandRight', 'HandTipLeft', 'HandTipRight'},
    'coco-17': {'SpineBase', 'SpineMid', 'SpineShoulder', 'Neck', 'Head', 'HandLeft',
                'HandRight', 'HandTipLeft', 'HandTipRight', 'ThumbLeft', 'ThumbRight',
                'FootLeft', 'FootRight'},
    'openpose-25': {'SpineMid', 'Neck', 'Head', 'HandLeft', 'HandRight', 'HandTipLeft',
                    'HandTipRight', 'ThumbLeft', 'ThumbRight', 'FootLeft', 'FootRight'},
    'kinect-v1-20': {'Neck', 'HandTipLeft', 'HandTipRight', 'ThumbLeft', 'ThumbRight'},
    'openni-15': {'SpineBase', 'Neck', 'WristLeft', 'WristRight', 'HandTipLeft', 'HandTipRight',
                  'ThumbLeft', 'ThumbRight', 'FootLeft', 'FootRight'},
}


def test_every_registered_layout_has_an_expectation():
    assert set(EXPECTED) == set(LAYOUTS)


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_a_frame_in_the_published_order_maps_joint_by_joint(name):
    layout = get_layout(name)
    spec = EXPECTED[name]
    assert set(spec) == set(NTU.joint_names)
    frame = np.random.default_rng(len(name)).normal(scale=0.5, size=(layout.num_joints, 3))
    mapped = remap(frame, joint_mapping(layout, NTU))
    for j, joint in enumerate(NTU.joint_names):
        want = sum(weight * frame[i] for i, weight in spec[joint].items())
        np.testing.assert_allclose(mapped[j], want, rtol=0, atol=1e-12, err_msg=joint)


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_the_map_says_which_joints_it_synthesises(name):
    mapping = joint_mapping(get_layout(name), NTU)
    assert set(mapping.synthesised) == SYNTHESISED.get(name, set())
    assert mapping.matrix.shape == (25, get_layout(name).num_joints)
    np.testing.assert_allclose(mapping.matrix.sum(axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_every_map_moves_with_the_body(name):
    """Rotating and shifting the tracker's frame rotates and shifts the mapped joints."""
    layout = get_layout(name)
    frames = np.random.default_rng(3).normal(size=(4, layout.num_joints, 3))
    angle = 0.7
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0.0],
                         [np.sin(angle), np.cos(angle), 0.0], [0.0, 0.0, 1.0]])
    shift = np.array([2.0, -1.0, 0.5])
    mapping = joint_mapping(layout, NTU)
    np.testing.assert_allclose(remap(frames @ rotation.T + shift, mapping),
                               remap(frames, mapping) @ rotation.T + shift, atol=1e-12)


def test_copies_are_exact_and_blends_follow_the_equation():
    src = Layout('src', ('a', 'b', 'c'), (-1, 0, 1), ())
    dst = Layout('dst', ('a', 'm', 'x'), (-1, 0, 1), ())
    table = {'m': mean_of('a', 'b', why='midpoint'), 'x': beyond('b', 'c', 0.5, why='past c')}
    mapping = build_joint_map(src, dst, table)
    frames = np.array([[[-0.0, 1e-300, 3.0], [1.0, 2.0, 5.0], [2.0, 4.0, 9.0]]])
    out = remap(frames, mapping)
    assert np.signbit(out[0, 0, 0]) and out[0, 0, 1] == 1e-300     # copied bit for bit
    np.testing.assert_array_equal(out[0, 1], (frames[0, 0] + frames[0, 1]) / 2)
    np.testing.assert_allclose(out[0, 2], frames[0, 2] + 0.5 * (frames[0, 2] - frames[0, 1]))
    assert mapping.synthesised == ('m', 'x')
    assert remap(frames.astype(np.float32), mapping).dtype == np.float32


def test_a_nan_in_a_joint_the_map_does_not_read_does_not_spread():
    coco = get_layout('coco-17')
    frame = np.random.default_rng(0).normal(size=(17, 3))
    frame[coco.index('nose')] = np.nan   # no NTU joint uses the nose
    mapping = joint_mapping(coco, NTU)
    assert coco.index('nose') not in mapping.used_sources
    assert np.isfinite(remap(frame, mapping)).all()
    frame[coco.index('left_ear')] = np.nan  # the head and the neck are made from the ears
    out = remap(frame, mapping)
    assert np.isnan(out[[NTU.index('Head'), NTU.index('Neck')]]).all()
    assert np.isfinite(np.delete(out, [NTU.index('Head'), NTU.index('Neck')], axis=0)).all()


def test_blends_must_sum_to_one_and_say_why():
    with pytest.raises(LayoutError, match='sum to 1'):
        Blend((('a', 0.5), ('b', 0.6)), 'too much')
    with pytest.raises(LayoutError, match='must say why'):
        Blend((('a', 1.0),), ' ')
    with pytest.raises(LayoutError, match='twice'):
        Blend((('a', 0.5), ('a', 0.5)), 'one joint twice')
    nested = blend_of({mean_of('a', 'b', why='ab'): 0.5, 'c': 0.5}, why='nested')
    assert dict(nested.weights) == {'a': 0.25, 'b': 0.25, 'c': 0.5}


def test_a_layout_that_cannot_supply_a_joint_even_by_synthesis_is_refused_naming_it():
    upper_body = Layout('upper-body', ('left_hip', 'right_hip', 'left_shoulder',
                                       'right_shoulder', 'left_ear', 'right_ear'),
                        (-1, 0, 0, 1, 2, 3), (('left_hip', 'right_hip'),))
    with pytest.raises(LayoutError) as error:
        build_joint_map(upper_body, NTU, COCO_17)
    message = str(error.value)
    assert "cannot map layout 'upper-body' onto 'ntu-25'" in message
    assert "ElbowLeft (as 'left_elbow')" in message
    assert "HandTipLeft (made from 'left_wrist', 'left_elbow')" in message
    assert 'SpineBase' not in message and 'Head' not in message   # those it can make


def test_a_table_naming_a_joint_the_model_lacks_is_refused():
    with pytest.raises(LayoutError, match=r"names joints \['Tail'\]"):
        joint_mapping(get_layout('coco-17'), NTU, {'Tail': 'nose'})


def test_the_readme_table_lists_every_layout_and_what_it_synthesises():
    readme = (REPO / 'README.md').read_text()
    section = readme.split('### Input layouts', 1)[1].split('\n\n**Frames.**', 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [cell.strip() for cell in line.strip('|').split('|')]
        if len(cells) == 5 and cells[1].startswith('`') and cells[1] != '`input_layout`':
            named = set(re.findall(r'\b[A-Z][A-Za-z]+\b', cells[4])) & set(NTU.joint_names)
            rows[cells[1].strip('`')] = set() if cells[4].startswith('none') else named
    assert set(rows) == set(LAYOUTS)
    for name, listed in rows.items():
        assert listed == SYNTHESISED.get(name, set()), name
