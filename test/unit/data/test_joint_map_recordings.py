"""Joint maps on recordings: H3.6M files in the published layout, the real CMU clips, the
real Kinect v2 recordings.

The H3.6M release (and the 17 joints 3D lifters output) now feed an NTU-25 model: through
``convert`` as a user would, and joint by joint against the forward kinematics. On the
real CMU motion, the joints a COCO-17 tracker would have are taken from the mocap and the
joints COCO-17 synthesises compared with where the mocap has them; on the real Kinect v2
recordings, likewise the joints of Kinect v1 and of NiTE.
"""
from __future__ import annotations

import numpy as np
import pytest
from bag_helpers import SKELETON_TOPIC
from sensor_files import REAL_SENSORS

from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.convert import main as convert
from ngc_ros.data.bvh import CGSPEED_METRES_PER_UNIT, bvh_positions, read_bvh
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.datasets import load_motion
from ngc_ros.data.expmap_skeletons import H36M_SKELETON
from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.data.real_sensors import load_real_sensors

NTU = get_layout('ntu-25')
H36M_32, H36M_17 = get_layout('h36m-32'), get_layout('h36m-17')
CLIPS = sorted(default_cmu_dir().glob('131_0*.bvh'))


def write_h36m(path, frames: np.ndarray) -> None:
    """Martinez et al.'s release layout: 99 comma-separated values per 50 Hz frame."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(''.join(','.join(f'{v:.6f}' for v in frame) + '\n' for frame in frames))


def h36m_recording(count: int = 60, seed: int = 0, scale: float = 0.2) -> np.ndarray:
    """Exp-map frames: a smooth random motion around the rest pose, root 1 m up (mm)."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, H36M_SKELETON.values_per_frame)
    t = np.arange(count)[:, None] / 50.0
    frames = scale * np.sin(2 * np.pi * 0.8 * t + phase)
    frames[:, :3] = [0.0, 1000.0, 0.0]
    return frames


def ntu(name: str) -> int:
    return NTU.index(name)


def test_convert_feeds_an_h36m_recording_to_the_ntu_layout(tmp_path, capsys):
    """The new user's command of the issue: it used to stop with 'no source for SpineBase'."""
    path = tmp_path / 'S5' / 'walking_1.txt'
    write_h36m(path, h36m_recording())
    bag = tmp_path / 'walk'
    assert convert([str(path), '--format', 'h36m', '--layout', 'ntu-25',
                    '--output', str(bag)]) == 0
    assert 'layout ntu-25' in capsys.readouterr().out
    frames = [joints_from_pose_array(m.decode()).joints
              for m in BagReader(bag).messages([SKELETON_TOPIC])]
    assert len(frames) == 36 and all(f.shape == (25, 3) for f in frames)   # 1.18 s at 30 Hz
    assert np.isfinite(frames).all()


def test_h36m_joints_land_where_the_forward_kinematics_puts_them(tmp_path):
    path = tmp_path / 'S1' / 'eating_1.txt'
    write_h36m(path, h36m_recording(seed=4))
    full = load_motion(path, 'h36m').positions[:, 0]            # (T, 32, 3), metres, z up
    mapped = load_motion(path, 'h36m', 'ntu-25').positions[:, 0]

    def h36m(name: str) -> np.ndarray:
        return full[:, H36M_32.index(name)]

    np.testing.assert_array_equal(mapped[:, ntu('SpineBase')], h36m('Hips'))
    np.testing.assert_array_equal(mapped[:, ntu('SpineShoulder')], h36m('Neck'))  # thorax
    np.testing.assert_array_equal(mapped[:, ntu('WristLeft')], h36m('LeftHand'))
    np.testing.assert_array_equal(mapped[:, ntu('FootRight')], h36m('RightToeBase'))
    np.testing.assert_allclose(mapped[:, ntu('Head')], (h36m('Head') + h36m('Head_End')) / 2)
    for side, end in (('Left', 'L_Wrist_End'), ('Right', 'R_Wrist_End')):
        wrist, tip = h36m(f'{side}Hand'), mapped[:, ntu(f'HandTip{side}')]
        # The finger tips: 18 cm from the wrist, straight on along the hand bone.
        np.testing.assert_allclose(np.linalg.norm(tip - wrist, axis=-1), 0.18, atol=1e-9)
        direction = (h36m(end) - wrist) / np.linalg.norm(h36m(end) - wrist, axis=-1)[:, None]
        np.testing.assert_allclose(tip, wrist + 0.18 * direction, atol=1e-9)


def test_the_17_joints_of_3d_lifters_agree_with_the_32_where_both_have_the_point(tmp_path):
    """h36m-17 copies the same H3.6M points; on a straight wrist (the exp-maps of the
    hands zeroed) its forearm-extrapolated finger tips fall within 1 cm of those the
    32-joint skeleton's hand bone gives."""
    path = tmp_path / 'S9' / 'greeting_1.txt'
    frames = h36m_recording(seed=7)
    for joint in ('LeftHand', 'RightHand', 'LeftHandThumb', 'RightHandThumb',
                  'LeftWristEnd', 'RightWristEnd'):
        start = 3 + 3 * H36M_SKELETON.joint_names.index(joint)
        frames[:, start:start + 3] = 0.0
    write_h36m(path, frames)
    from_32 = load_motion(path, 'h36m', 'ntu-25').positions
    lifted = load_motion(path, 'h36m', 'h36m-17')        # what a 3D lifter outputs
    from_17 = remap(lifted.positions, joint_mapping(H36M_17, NTU))
    synthesised_17 = set(joint_mapping(H36M_17, NTU).synthesised)
    synthesised_32 = set(joint_mapping(H36M_32, NTU).synthesised)
    for joint in set(NTU.joint_names) - synthesised_17 - synthesised_32:
        np.testing.assert_array_equal(from_17[..., ntu(joint), :], from_32[..., ntu(joint), :])
    for joint in ('Neck', 'Head'):
        np.testing.assert_allclose(from_17[..., ntu(joint), :], from_32[..., ntu(joint), :])
    for side in ('Left', 'Right'):
        gap = np.linalg.norm(from_17[..., ntu(f'HandTip{side}'), :]
                             - from_32[..., ntu(f'HandTip{side}'), :], axis=-1)
        assert gap.max() < 0.01


#: Mean distance (m) allowed between a joint COCO-17 synthesises from the mocap's own
#: shoulders, elbows, wrists, hips, knees and ankles, and the mocap point the default
#: model's training data uses for it. Measured on the three clips: SpineMid 2.3, Hand
#: 2.3-4.9, Thumb 4.7-8.4, HandTip 7.8-12.2, Foot (the ankle standing in) 11.8-12.7 cm;
#: SpineBase and SpineShoulder are the same midpoints of the hips and shoulders on both
#: sides (Kinect-like; CMU's own root is ~10 cm above the hip joints, its Chest2 ~8 cm
#: below the shoulder line).
COCO_FROM_MOCAP_TOLERANCE_M = {
    'SpineBase': 1e-9, 'SpineMid': 0.04, 'SpineShoulder': 1e-9, 'HandLeft': 0.06,
    'HandRight': 0.06, 'ThumbLeft': 0.10, 'ThumbRight': 0.10, 'HandTipLeft': 0.15,
    'HandTipRight': 0.15, 'FootLeft': 0.15, 'FootRight': 0.15}
COCO_FROM_CMU = {f'{side}_{part}': f'{side.title()}{cmu}' for side in ('left', 'right')
                 for part, cmu in (('shoulder', 'Shoulder'), ('elbow', 'Elbow'),
                                   ('wrist', 'Wrist'), ('hip', 'Hip'), ('knee', 'Knee'),
                                   ('ankle', 'Ankle'))}


@pytest.mark.skipif(not CLIPS, reason='CMU clips not present')
@pytest.mark.parametrize('clip', CLIPS, ids=lambda p: p.stem)
def test_coco_17_synthesis_lands_near_the_mocap_points_on_real_motion(clip):
    cmu = get_layout('cmu-38')
    motion = read_bvh(clip)
    positions = y_up_to_z_up(bvh_positions(motion, CGSPEED_METRES_PER_UNIT, end_sites=True))
    reference = remap(positions, joint_mapping(cmu, NTU))
    coco = get_layout('coco-17')
    tracker = np.full((len(positions), coco.num_joints, 3), np.nan)   # face points unseen
    for coco_joint, cmu_joint in COCO_FROM_CMU.items():
        tracker[:, coco.index(coco_joint)] = positions[:, cmu.index(cmu_joint)]
    mapped = remap(tracker, joint_mapping(coco, NTU))
    for joint, tolerance in COCO_FROM_MOCAP_TOLERANCE_M.items():
        error = np.linalg.norm(mapped[:, ntu(joint)] - reference[:, ntu(joint)], axis=-1)
        assert error.mean() < tolerance, (joint, error.mean())
    for joint in ('ElbowLeft', 'KneeRight'):   # copied: exactly the mocap's
        np.testing.assert_array_equal(mapped[:, ntu(joint)], reference[:, ntu(joint)])
    assert np.isnan(mapped[:, [ntu('Head'), ntu('Neck')]]).all()   # made from the ears


_V2_PARTS = {'SHOULDER': 'Shoulder', 'ELBOW': 'Elbow', 'HIP': 'Hip', 'KNEE': 'Knee'}
#: The Kinect v1 and NiTE joints as a Kinect v2 has them, at the same anatomical points:
#: Kinect v1's spine, hands and feet are v2's; NiTE's neck is the top of the sternum (v2's
#: SpineShoulder), its torso the mid-back, its hand the palm and its foot the ankle.
TRACKER_FROM_KINECT_V2 = {
    'kinect-v1-20': {
        'HIP_CENTER': 'SpineBase', 'SPINE': 'SpineMid', 'SHOULDER_CENTER': 'SpineShoulder',
        'HEAD': 'Head', **{f'{part}_{side.upper()}': f'{v2}{side}' for side in ('Left', 'Right')
                           for part, v2 in (*_V2_PARTS.items(), ('WRIST', 'Wrist'),
                                            ('HAND', 'Hand'), ('ANKLE', 'Ankle'),
                                            ('FOOT', 'Foot'))}},
    'openni-15': {
        'HEAD': 'Head', 'NECK': 'SpineShoulder', 'TORSO': 'SpineMid',
        **{f'{side.upper()}_{part}': f'{v2}{side}' for side in ('Left', 'Right')
           for part, v2 in (*_V2_PARTS.items(), ('HAND', 'Hand'), ('FOOT', 'Ankle'))}},
}
#: Mean distance (m) allowed between a joint synthesised from those and the Kinect v2's own
#: (tracked frames). Measured on the seven recordings: Neck 0.3-1.8 cm; Kinect v1 HandTip
#: 2.4-6.7, Thumb 4.0-6.7 cm; NiTE SpineBase 3.2-3.6 (the hips' midpoint), Wrist 1.5-4.3,
#: HandTip 2.5-4.0, Thumb 4.0-7.0, Foot (the ankle standing in) 8.9-14.7 cm.
FROM_KINECT_V2_TOLERANCE_M = {'SpineBase': 0.05, 'Neck': 0.025, 'Wrist': 0.06,
                              'HandTip': 0.08, 'Thumb': 0.08, 'Foot': 0.17}


@pytest.mark.skipif(not REAL_SENSORS.is_dir(), reason='real sensor recordings not present')
@pytest.mark.parametrize('layout', sorted(TRACKER_FROM_KINECT_V2))
def test_kinect_v1_and_nite_synthesis_lands_near_the_real_kinect_v2_joints(layout):
    tracker, table = get_layout(layout), TRACKER_FROM_KINECT_V2[layout]
    mapping = joint_mapping(tracker, NTU)
    recordings = [r for r in load_real_sensors(REAL_SENSORS) if r.layout == 'ntu-25']
    assert len(recordings) == 7
    for recording in recordings:
        frames = recording.positions[:, [ntu(table[joint]) for joint in tracker.joint_names]]
        mapped = remap(frames, mapping)
        for joint in NTU.joint_names:
            real = recording.positions[:, ntu(joint)]
            if joint not in mapping.synthesised:   # copied: exactly the Kinect v2 joint
                np.testing.assert_array_equal(mapped[:, ntu(joint)], real)
                continue
            tracked = recording.confidence[:, ntu(joint)] == 2
            error = np.linalg.norm(mapped[tracked, ntu(joint)] - real[tracked], axis=-1)
            part = joint.removesuffix('Left').removesuffix('Right')
            assert error.mean() < FROM_KINECT_V2_TOLERANCE_M[part], (recording.name, joint)
