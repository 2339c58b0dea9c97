"""`convert`: dataset files of every supported format into skeleton bags."""

from __future__ import annotations

import numpy as np
import pytest
from bag_helpers import LABEL_TOPIC, SKELETON_TOPIC

from msg_adapters.body_tracking import bodies_from_marker_array
from msg_adapters.skeleton import joints_from_pose_array
from ngc_ros.bags.dataset_bags import BODY_TRACKING_TOPIC, DEFAULT_START_NS
from ngc_ros.bags.reader import BagReader
from ngc_ros.cli.convert import main as convert
from ngc_ros.data.bvh import CGSPEED_METRES_PER_UNIT
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON

CMU = default_cmu_dir()
WALK = CMU / '131_01.bvh'  # 994 frames at 120 Hz: 8.27 s
needs_cmu = pytest.mark.skipif(not WALK.exists(), reason='CMU clips not present')


def _frames(bag, topic=SKELETON_TOPIC):
    """(stamp ns, joints) of every PoseArray in a bag."""
    frames = (joints_from_pose_array(m.decode()) for m in BagReader(bag).messages([topic]))
    return [(frame.stamp_ns, frame.joints) for frame in frames]


@needs_cmu
def test_bvh_clip_becomes_a_30_hz_ntu_bag(tmp_path, capsys):
    bag = tmp_path / 'walk'
    assert convert([str(WALK), '--format', 'bvh', '--layout', 'ntu-25', '--output',
                    str(bag)]) == 0
    assert 'label walk' in capsys.readouterr().out
    reader = BagReader(bag)
    assert reader.topics[SKELETON_TOPIC].type_name == 'geometry_msgs/msg/PoseArray'
    frames = _frames(bag)
    assert len(frames) == int(8.27 * 30) + 1
    stamps = np.array([s for s, _ in frames])
    assert stamps[0] == DEFAULT_START_NS
    assert np.allclose(np.diff(stamps), 1e9 / 30, atol=1)
    joints = np.stack([j for _, j in frames])
    assert joints.shape[1:] == (25, 3)
    heights = joints[:, :, 2].max(axis=1) - joints[:, :, 2].min(axis=1)
    assert 1.0 < np.median(heights) < 1.6  # metres, z up: a standing adult
    labels = [m.decode().data for m in reader.messages([LABEL_TOPIC])]
    assert labels == ['walk'] * len(frames)


@needs_cmu
def test_tracker_imperfections_are_seeded(tmp_path):
    def make(folder, seed):
        bag = tmp_path / folder / 'noisy'
        convert([str(WALK), '--format', 'bvh', '--output', str(bag), '--jitter-ms', '5',
                 '--drop-prob', '0.1', '--gap-at', '2:1', '--seed', str(seed)])
        return bag

    first, again, other = make('a', 3), make('b', 3), make('c', 4)
    for name in ('noisy_0.mcap', 'metadata.yaml'):
        assert (first / name).read_bytes() == (again / name).read_bytes()
    stamps = (np.array([s for s, _ in _frames(first)]) - DEFAULT_START_NS) / 1e9
    assert not np.any((stamps >= 2.0) & (stamps < 3.0))  # the gap
    nominal = int(8.27 * 30) + 1 - 30
    assert 0.8 * nominal < len(stamps) < 0.97 * nominal  # about 10 % dropped
    periods = np.diff(stamps)
    assert periods.min() > 0 and np.std(periods[periods < 0.05] - 1 / 30) > 0.002  # jitter
    assert [s for s, _ in _frames(other)] != [s for s, _ in _frames(first)]


@needs_cmu
def test_asf_amc_clip(tmp_path):
    bag = tmp_path / 'jump'
    assert convert([str(CMU / '01_01.amc'), '--format', 'asf-amc', '--output', str(bag),
                    '--rate', '15']) == 0
    frames = _frames(bag)
    assert len(frames) == int(2750 / 120 * 15) + 1  # 22.9 s at 15 Hz
    assert frames[0][1].shape == (31, 3)  # the ASF skeleton's own layout


def _write_motion_text(path, frames):
    path.write_text('\n'.join(','.join(f'{v:.6f}' for v in row) for row in frames) + '\n')


def test_h36m_exp_map_file_in_metres_z_up(tmp_path):
    frames = np.zeros((50, H36M_SKELETON.values_per_frame))
    frames[:, :3] = [1000.0, 2000.0, 500.0]  # root position in mm, y up
    path = tmp_path / 'walking_1.txt'
    _write_motion_text(path, frames)
    bag = tmp_path / 'h36m'
    assert convert([str(path), '--format', 'h36m', '--output', str(bag)]) == 0
    result = _frames(bag)
    assert len(result) == 30  # 0.98 s at 30 Hz
    np.testing.assert_allclose(result[0][1][0], [0.5, 1.0, 2.0], atol=1e-9)  # (z, x, y) in m
    labels = {m.decode().data for m in BagReader(bag).messages([LABEL_TOPIC])}
    assert labels == {'walking'}


def test_cmu_li_exp_map_file_scales_root_and_bones(tmp_path):
    frames = np.zeros((25, CMU_LI_SKELETON.values_per_frame))
    frames[:, :3] = [10.0, 20.0, 5.0]  # raw ASF units
    path = tmp_path / 'basketball_signal_2.txt'
    _write_motion_text(path, frames)
    bag = tmp_path / 'cmu_li'
    assert convert([str(path), '--format', 'cmu-li', '--output', str(bag)]) == 0
    stamp, joints = _frames(bag)[0]
    np.testing.assert_allclose(joints[0], np.array([5.0, 10.0, 20.0]) * CGSPEED_METRES_PER_UNIT)
    assert joints.shape == (38, 3)
    assert {m.decode().data for m in BagReader(bag).messages([LABEL_TOPIC])} == {
        'basketball_signal'}


def _ntu_body(body_id, joints):
    lines = [f'{body_id} 0 1 1 1 1 0 0.02 0.05 2', '25']
    lines += [f'{x} {y} {z} 277 191 1036 519 -0.2 0.05 0.96 -0.12 2' for x, y, z in joints]
    return lines


def test_ntu_two_bodies_as_body_tracking_markers(tmp_path):
    lines = ['40']
    for frame in range(40):
        first = np.column_stack([np.linspace(-0.3, 0.3, 25), np.full(25, 0.2 + frame / 100),
                                 np.full(25, 3.0)])
        bodies = [('72057594037931101', first)]
        if frame >= 10:  # the second person enters
            bodies.append(('72057594037931102', first + [1.0, 0.0, 0.0]))
        lines.append(str(len(bodies)))
        for body_id, joints in bodies:
            lines += _ntu_body(body_id, joints)
    path = tmp_path / 'S001C002P003R002A058.skeleton'
    path.write_text('\n'.join(lines) + '\n')
    bag = tmp_path / 'ntu'
    assert convert([str(path), '--format', 'ntu', '--message', 'body_markers', '--output',
                    str(bag)]) == 0
    reader = BagReader(bag)
    assert reader.topics[BODY_TRACKING_TOPIC].type_name == 'visualization_msgs/msg/MarkerArray'
    counts = [len(bodies_from_marker_array(m.decode(), 25).bodies)
              for m in reader.messages([BODY_TRACKING_TOPIC])]
    assert counts[0] == 1 and counts[-1] == 2
    label = next(reader.messages([LABEL_TOPIC])).decode().data
    assert label == 'handshaking'


@pytest.mark.parametrize(('args', 'code', 'message'), [
    (['missing.bvh', '--format', 'bvh'], 3, 'no such file'),
    (['clip.txt', '--format', 'bvh'], 4, 'must end in .bvh'),
    (['walking_1.txt', '--format', 'h36m'], 4, 'expected 99 comma-separated values'),
])
def test_bad_inputs_are_clean_errors(tmp_path, capsys, args, code, message):
    (tmp_path / 'clip.txt').write_text('1,2,3\n')
    (tmp_path / 'walking_1.txt').write_text('1,2,3\n')
    args = [str(tmp_path / args[0]), *args[1:], '--output', str(tmp_path / 'out')]
    assert convert(args) == code
    assert message in capsys.readouterr().err
    assert not (tmp_path / 'out').exists()


@needs_cmu
def test_layout_that_cannot_be_mapped(tmp_path, capsys):
    assert convert([str(WALK), '--format', 'bvh', '--layout', 'k4abt-32', '--output',
                    str(tmp_path / 'out')]) == 4
    assert "cannot map layout 'cmu-bvh-31' onto 'k4abt-32'" in capsys.readouterr().err
