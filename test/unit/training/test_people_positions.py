"""The default model's training data: xz releases, the taxonomy, other bodies, real-like noise.

Each piece is checked against what it must do on inputs the test controls: files
written in the published layouts (compressed as the shipped copy is), noise whose
statistics are known, a clip whose posture the test sets.
"""
from __future__ import annotations

import lzma

import numpy as np
import pytest

from ngc_ros.data import h36m, taxonomy
from ngc_ros.data.body_proportions import Proportions, person_skeleton, segment_name
from ngc_ros.data.bvh import CGSPEED_METRES_PER_UNIT
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON, forward_kinematics
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.motion_text import read_motion_text
from ngc_ros.data.sensor_noise import NoiseSpread, sampled_tracker_noise
from ngc_ros.data.tracker_stream import JointNoise, add_joint_noise
from ngc_ros.training.people_positions import (
    cmu_clips,
    cmu_labels,
    h36m_clips,
    h36m_labels,
    mirror_drawn,
    mirrored,
    people_positions_data,
    posture_labels,
)

NTU = get_layout('ntu-25')


def write_motion(path, frames: np.ndarray, compressed: bool = True):
    """``frames`` as the release's comma-separated text, xz-compressed like the shipped copy."""
    text = '\n'.join(','.join(f'{v:.6f}' for v in row) for row in frames) + '\n'
    path.parent.mkdir(parents=True, exist_ok=True)
    if compressed:
        path = path.with_name(path.name + '.xz')
        path.write_bytes(lzma.compress(text.encode('ascii')))
    else:
        path.write_text(text)
    return path


def test_a_txt_path_reads_its_xz_twin_with_the_same_values(tmp_path):
    frames = np.random.default_rng(0).normal(size=(5, 99))
    write_motion(tmp_path / 'plain' / 'walking_1.txt', frames, compressed=False)
    write_motion(tmp_path / 'xz' / 'walking_1.txt', frames)
    plain = read_motion_text(tmp_path / 'plain' / 'walking_1.txt', 99)
    np.testing.assert_array_equal(read_motion_text(tmp_path / 'xz' / 'walking_1.txt', 99), plain)
    np.testing.assert_array_equal(read_motion_text(tmp_path / 'xz' / 'walking_1.txt.xz', 99),
                                  plain)
    np.testing.assert_allclose(plain, frames, atol=1e-6)
    with pytest.raises(FileNotFoundError, match='walking_2.txt.xz'):
        read_motion_text(tmp_path / 'xz' / 'walking_2.txt', 99)


def test_the_h36m_reader_loads_a_compressed_release(tmp_path):
    frames = np.random.default_rng(1).normal(scale=0.1, size=(8, 99))
    for sub in h36m.SUBACTIONS:
        write_motion(tmp_path / 'S1' / f'eating_{sub}.txt', frames)
    loaded = h36m.load_h36m(tmp_path, [1], ['eating'])
    assert sorted(loaded) == [(1, 'eating', 1), (1, 'eating', 2)]
    np.testing.assert_allclose(loaded[1, 'eating', 1], frames[::2], atol=1e-6)


def test_every_source_label_has_one_class_and_unknown_is_none():
    sources = [s for group in taxonomy.TAXONOMY.values() for s in group]
    assert len(sources) == len(set(sources))
    assert set(h36m.ACTIONS) <= set(sources)
    assert taxonomy.taxonomy_class('walk') == taxonomy.taxonomy_class('walkingdog') == 'walking'
    assert taxonomy.taxonomy_class('walking') == 'walking'          # a class is its own class
    assert taxonomy.taxonomy_class('juggling') is None
    assert taxonomy.UNKNOWN not in taxonomy.CLASSES
    assert taxonomy.CLASSES[taxonomy.class_index('eating')] == 'sitting'
    with pytest.raises(KeyError, match='juggling'):
        taxonomy.class_index('juggling')


def test_left_and_right_bones_share_a_segment():
    assert segment_name('LeftUpLeg') == segment_name('RightUpLeg') == 'UpLeg'
    assert segment_name('LThumb_End') == segment_name('RThumb_End')
    assert segment_name('L_Wrist_End') == segment_name('R_Wrist_End')
    assert segment_name('Spine1') == 'Spine1'


def test_a_drawn_person_scales_bones_symmetrically_and_reproducibly():
    body, stature = person_skeleton(H36M_SKELETON, seed=3)
    again, _ = person_skeleton(H36M_SKELETON, seed=3)
    np.testing.assert_array_equal(body.offsets, again.offsets)
    names = H36M_SKELETON.joint_names
    lengths = np.linalg.norm(body.offsets, axis=1) / np.maximum(
        np.linalg.norm(H36M_SKELETON.offsets, axis=1), 1e-12)
    for left in (n for n in names if n.startswith('Left')):
        right = 'Right' + left[4:]
        if np.linalg.norm(H36M_SKELETON.offsets[names.index(left)]) > 0:
            assert lengths[names.index(left)] == pytest.approx(lengths[names.index(right)])
    assert not np.allclose(body.offsets, H36M_SKELETON.offsets)
    # With no segment spread, every bone is the stature factor times the release's.
    uniform, factor = person_skeleton(CMU_LI_SKELETON, seed=5, proportions=Proportions(0.1, 0.0))
    np.testing.assert_allclose(uniform.offsets, CMU_LI_SKELETON.offsets * factor)
    frames = np.random.default_rng(2).normal(scale=0.3, size=(4, CMU_LI_SKELETON.values_per_frame))
    frames[:, :3] = 0.0
    np.testing.assert_allclose(forward_kinematics(uniform, frames),
                               forward_kinematics(CMU_LI_SKELETON, frames) * factor, atol=1e-9)
    assert stature > 0


def test_default_noise_keeps_the_white_noise_stream():
    """Seeds of the old white noise with frozen joints draw the same numbers as before."""
    frames = np.zeros((40, 3, 3))
    noise = JointNoise(jitter_m=0.01, hold_prob=0.1, seed=4)
    rng = np.random.default_rng(4)
    expected = rng.normal(0.0, 0.01, frames.shape)
    starts = np.argwhere(rng.random(frames.shape[:2]) < 0.1)
    lengths = rng.integers(2, 7, len(starts))
    for (frame, joint), length in zip(starts, lengths, strict=True):
        if frame > 0:
            expected[frame:frame + length, joint] = expected[frame - 1, joint]
    np.testing.assert_array_equal(add_joint_noise(frames, noise), expected)


def test_correlated_scaled_noise_has_the_asked_statistics():
    frames = np.zeros((20000, 2, 3))
    noise = JointNoise(jitter_m=0.002, hold_prob=0.0, joint_scales=(1.0, 4.0), correlation=0.6,
                       seed=1)
    noisy = add_joint_noise(frames, noise)
    sd = noisy.std(axis=(0, 2))
    np.testing.assert_allclose(sd, [0.002, 0.008], rtol=0.05)
    lag1 = np.mean([np.corrcoef(noisy[1:, j, a], noisy[:-1, j, a])[0, 1]
                    for j in range(2) for a in range(3)])
    assert lag1 == pytest.approx(0.6, abs=0.03)
    # var(2nd difference) / var(1st) is 3 - rho for AR(1) noise (3 when white).
    d1, d2 = np.diff(noisy, axis=0), np.diff(noisy, 2, axis=0)
    assert (d2 ** 2).mean() / (d1 ** 2).mean() == pytest.approx(2.4, abs=0.1)


def test_inferred_joints_sit_off_for_episodes_on_the_noisiest_joints():
    frames = np.zeros((3000, 2, 3))
    quiet = JointNoise(jitter_m=0.0, hold_prob=0.0, joint_scales=(1.0, 10.0), seed=2)
    assert not add_joint_noise(frames, quiet).any()
    inferred = JointNoise(jitter_m=0.0, hold_prob=0.0, joint_scales=(1.0, 10.0),
                          inferred_prob=0.01, inferred_frames=(5, 5), inferred_offset_m=0.03,
                          seed=2)
    off = np.abs(add_joint_noise(frames, inferred)).max(axis=2) > 0
    assert off[:, 1].mean() > 5 * off[:, 0].mean() > 0   # weighted by the joint scales
    with pytest.raises(ValueError, match='correlation'):
        JointNoise(correlation=1.0)


def test_sampled_trackers_stay_in_their_spread_and_repeat_per_seed():
    spread = NoiseSpread()
    draws = [sampled_tracker_noise(seed) for seed in range(50)]
    assert draws[7] == sampled_tracker_noise(7)
    rates = {rate for rate, _, _ in draws}
    assert rates <= set(spread.rates_hz) and len(rates) > 1
    levels = [noise.jitter_m / draws[0][2].jitter_m for _, _, noise in draws]
    assert max(levels) / min(levels) > 3                  # quieter and noisier trackers
    for _, timing, noise in draws:
        assert spread.stamp_jitter_ms[0] <= timing.jitter_ms <= spread.stamp_jitter_ms[1]
        assert spread.correlation[0] <= noise.correlation <= spread.correlation[1]
        assert len(noise.joint_scales) == NTU.num_joints


def test_posture_labels_follow_the_pelvis_height():
    fps = 50.0
    frames = np.zeros((300, NTU.num_joints, 3))
    height = np.where(np.arange(300) < 150, 0.9, 0.5)      # stands, then sits
    frames[:, NTU.index('SpineBase'), 2] = height
    labels = posture_labels(frames, fps)
    sitting, standing = taxonomy.class_index('sitting'), taxonomy.class_index('standing')
    assert (labels[:120] == standing).all() and (labels[180:] == sitting).all()
    # A 0.2 s dip is smoothed away by the 1 s median.
    frames[200:210, NTU.index('SpineBase'), 2] = 0.9
    frames[50:60, NTU.index('SpineBase'), 2] = 0.5
    assert (posture_labels(frames, fps)[:120] == standing).all()


def _release_tree(root, broken_test_subject: bool = True):
    """A tiny H3.6M + CMU (Li et al.) tree; S5's file is garbage: reading it would fail."""
    rng = np.random.default_rng(0)
    for subject in (1, 6, 7, 8, 9, 11):
        for action in ('walking', 'sitting'):
            frames = rng.normal(scale=0.05, size=(120, 99))
            frames[:, 3:6] = 0.0
            # The root's per-frame step (mm, in its own frame): the walker travels 0.75 m/s.
            frames[:, :3] = (0.0, 0.0, 15.0 if action == 'walking' else 0.0)
            write_motion(root / 'h36m' / f'S{subject}' / f'{action}_1.txt', frames)
    if broken_test_subject:
        (root / 'h36m' / 'S5').mkdir(parents=True)
        (root / 'h36m' / 'S5' / 'walking_1.txt.xz').write_bytes(b'not xz')
    for n in (1, 2):
        frames = rng.normal(scale=0.05, size=(240, 117))
        frames[:, :3] = 0.0
        write_motion(root / 'cmu_li' / 'train' / 'jumping' / f'jumping_{n}.txt', frames,
                     compressed=False)


def test_the_training_data_reads_both_releases_and_never_the_test_subject(tmp_path):
    _release_tree(tmp_path)
    data = people_positions_data(tmp_path, tau=10, horizon=10, stride=4)
    assert data.class_names == taxonomy.CLASSES and data.layout == 'ntu-25'
    assert data.taxonomy == dict(taxonomy.TAXONOMY)
    assert data.train.observed.shape[1:] == (10, 25, 3) and len(data.val) > 0
    used = {taxonomy.CLASSES[c] for c in np.unique(data.train.labels)}
    assert {'walking', 'jumping', 'still'} <= used and used <= {'walking', 'jumping', 'still',
                                                                'sitting', 'standing'}
    # Absent takes are named; S5's garbage file was never opened (it would raise).
    assert 'S1/eating_1' in data.description and 'validation S11' in data.description
    refit = people_positions_data(tmp_path, tau=10, horizon=10, stride=4, refit=True)
    assert len(refit.train) > len(data.train)             # S11 trains too


def test_a_walk_is_walking_where_the_pelvis_travels_and_still_where_it_stands():
    from ngc_ros.data.motion_segments import locomotion_segments
    fps = 50.0
    speed = np.concatenate([np.zeros(100), np.full(200, 1.2), np.zeros(150)])   # m/s
    speed[20:30] = 1.0                                     # a 0.2 s shuffle: too short
    frames = np.zeros((len(speed), 3, 3))
    frames[:, 0, 0] = np.concatenate([[0.0], np.cumsum(speed[1:]) / fps])
    segments = locomotion_segments(frames, fps, 'walk', 'still')
    assert [label for _, label in segments] == ['still', 'walk', 'still']
    assert segments[1][0] == pytest.approx(2.0, abs=0.4) and segments[2][0] == pytest.approx(
        6.0, abs=0.4)


def _take(pelvis_height: float, fps: float = 50.0) -> np.ndarray:
    """10 s of an NTU-25 body whose pelvis stands 4 s, travels 1 m/s for 4 s, stands 2 s."""
    layout = get_layout('ntu-25')
    speed = np.concatenate([np.zeros(200), np.full(200, 1.0), np.zeros(100)])
    positions = np.zeros((len(speed), 25, 3))
    positions[:, :, 0] = np.cumsum(speed)[:, None] / fps
    positions[:, layout.index('SpineBase'), 2] = pelvis_height
    positions[:, [layout.index('AnkleLeft'), layout.index('AnkleRight')], 2] = 0.1
    return positions


@pytest.mark.parametrize('action', ['walking', 'waiting', 'greeting'])
def test_an_upright_h36m_frame_is_walking_exactly_where_the_pelvis_travels(action):
    labels = h36m_labels(action, _take(1.0), 50.0)
    names = [taxonomy.CLASSES[c] for c in labels]
    still = 'gesturing' if action == 'greeting' else 'standing'
    assert names[:180] == [still] * 180 and names[220:380] == ['walking'] * 160
    assert names[420:] == [still] * 80


def test_a_seated_or_sitting_down_frame_keeps_its_class_while_the_pelvis_travels():
    assert set(h36m_labels('sittingdown', _take(1.0), 50.0)) == {
        taxonomy.class_index('sitting_down')}
    seated = _take(0.4)
    seated[:100, get_layout('ntu-25').index('SpineBase'), 2] = 1.0   # stood, then sat
    labels = h36m_labels('eating', seated, 50.0)
    assert set(labels[150:]) == {taxonomy.class_index('sitting')}


@pytest.mark.parametrize('action, kept', [('basketball', 'ball_sports'),
                                           ('directing_traffic', 'gesturing'),
                                           ('walking', 'standing')])
def test_cmu_upright_frames_are_walking_exactly_where_the_pelvis_travels_when_asked(action,
                                                                                  kept):
    names = [taxonomy.CLASSES[c] for c in cmu_labels(action, _take(1.0), 50.0, True)]
    assert names[:180] == [kept] * 180 and names[220:380] == ['walking'] * 160
    assert names[420:] == [kept] * 80
    assert set(cmu_labels(action, _take(1.0), 50.0, False)) == {taxonomy.class_index(action)}


@pytest.mark.parametrize('action', ['running', 'jumping'])
def test_cmu_running_and_jumping_keep_their_class_while_the_pelvis_travels(action):
    assert set(cmu_labels(action, _take(1.0), 50.0, True)) == {taxonomy.class_index(action)}


def _dribblers(root) -> None:
    """Two CMU basketball files in the release tree ``root``: a dribbler crossing at
    1.2 m/s for 2 s, then standing 2 s (120 Hz)."""
    rng = np.random.default_rng(1)
    for n in (1, 2):
        frames = rng.normal(scale=0.002, size=(480, 117))   # a steady body ...
        frames[:, :6] = 0.0      # ... whose root does not turn, on the path below
        frames[:, 0] = np.minimum(np.arange(480), 240) * 0.01 / CGSPEED_METRES_PER_UNIT
        write_motion(root / 'cmu_li' / 'train' / 'basketball' / f'basketball_{n}.txt',
                     frames, compressed=False)


def test_locomotion_labels_relabel_both_cmu_splits_and_move_no_joint(tmp_path):
    """With the option, both basketball files (one trains, the highest-numbered
    validates) are ``walking`` where the pelvis travels and ``ball_sports`` where it
    stands; the positions and the jumping files' labels are those without it."""
    _release_tree(tmp_path)
    _dribblers(tmp_path)
    plain_train, plain_val = cmu_clips(tmp_path / 'cmu_li', 0)
    train, val = cmu_clips(tmp_path / 'cmu_li', 0, locomotion=True)
    assert {c.name for c in val} >= {'cmu train/basketball_2'}
    walking, ball = taxonomy.class_index('walking'), taxonomy.class_index('ball_sports')
    for a, b in zip(plain_train + plain_val, train + val, strict=True):
        np.testing.assert_array_equal(a.positions, b.positions)
        if 'basketball' not in a.name:
            np.testing.assert_array_equal(a.labels, b.labels)
            continue
        assert set(a.labels) == {ball}
        np.testing.assert_array_equal(b.labels[:200], walking)
        np.testing.assert_array_equal(b.labels[280:], ball)


def test_the_training_data_takes_the_locomotion_labels_only_when_asked(tmp_path):
    _release_tree(tmp_path)
    _dribblers(tmp_path)
    plain = people_positions_data(tmp_path, tau=10, horizon=10, stride=4)
    relabelled = people_positions_data(tmp_path, tau=10, horizon=10, stride=4,
                                       locomotion_labels=True)
    for split in ('train', 'val'):
        before, after = getattr(plain, split), getattr(relabelled, split)
        np.testing.assert_array_equal(before.observed, after.observed)
        changed = before.labels != after.labels
        assert changed.any(), split
        assert set(before.labels[changed]) == {taxonomy.class_index('ball_sports')}
        assert set(after.labels[changed]) == {taxonomy.class_index('walking')}
    assert 'locomotion' in relabelled.description and 'locomotion' not in plain.description


def test_the_mirror_image_of_a_person_swaps_sides_and_keeps_every_bone():
    rng = np.random.default_rng(3)
    pose = rng.normal(size=(4, NTU.num_joints, 3))
    image = mirrored(pose)
    left, right = NTU.index('HandLeft'), NTU.index('HandRight')
    np.testing.assert_array_equal(image[:, left], pose[:, right] * [1, -1, 1])
    np.testing.assert_array_equal(image[:, NTU.index('Head')], pose[:, NTU.index('Head')]
                                  * [1, -1, 1])
    np.testing.assert_array_equal(mirrored(image), pose)
    lengths = [np.linalg.norm(pose[:, a] - pose[:, b], axis=-1) for a, b in NTU.edges()]
    imaged = {frozenset((NTU.joint_names[a], NTU.joint_names[b])):
              np.linalg.norm(image[:, a] - image[:, b], axis=-1) for a, b in NTU.edges()}
    for (a, b), length in zip(NTU.edges(), lengths, strict=True):
        twin = frozenset(NTU.joint_names[j].replace('Left', '#').replace('Right', 'Left')
                         .replace('#', 'Right') for j in (a, b))
        np.testing.assert_allclose(imaged[twin], length)      # its side's twin bone


def test_mirroring_is_drawn_for_half_of_the_takes_and_only_when_asked():
    pose = np.random.default_rng(4).normal(size=(2, NTU.num_joints, 3))
    flipped = [not np.array_equal(mirror_drawn(pose, seed, True), pose) for seed in range(400)]
    assert 0.4 < np.mean(flipped) < 0.6
    assert all(np.array_equal(mirror_drawn(pose, seed, False), pose) for seed in range(50))
    assert [not np.array_equal(mirror_drawn(pose, seed, True), pose)
            for seed in range(400)] == flipped                     # reproducible per seed


def test_mirroring_touches_training_takes_and_files_only(tmp_path):
    """``mirror`` reflects some training takes and CMU files; the validation takes (S11,
    the held-out CMU file) and the default recipe's windows stay as they were."""
    _release_tree(tmp_path)
    plain = people_positions_data(tmp_path, tau=10, horizon=10, stride=4)
    mirror = people_positions_data(tmp_path, tau=10, horizon=10, stride=4, mirror=True)
    np.testing.assert_array_equal(mirror.val.observed, plain.val.observed)
    assert len(mirror.train) == len(plain.train)
    assert not np.array_equal(mirror.train.observed, plain.train.observed)
    assert 'mirrored' in mirror.description and 'mirrored' not in plain.description
    takes = h36m_clips(tmp_path / 'h36m', (1, 6, 7, 8, 9), 0)[0]
    flipped = h36m_clips(tmp_path / 'h36m', (1, 6, 7, 8, 9), 0, mirror=True)[0]
    changed = [not np.array_equal(a.positions, b.positions) for a, b in zip(takes, flipped,
                                                                            strict=True)]
    assert any(changed) and not all(changed)
    for a, b, was in zip(takes, flipped, changed, strict=True):
        np.testing.assert_array_equal(b.positions, mirrored(a.positions) if was else
                                      a.positions)
        np.testing.assert_array_equal(a.labels, b.labels)
