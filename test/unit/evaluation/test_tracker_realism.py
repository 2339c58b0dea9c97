"""The realism report: real and simulated trackers measured alike, in one markdown table."""
from __future__ import annotations

import numpy as np
import pytest
from sensor_files import write_kinect_v2_csv

from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.data.sensor_noise import KINECT_V2_NOISE
from ngc_ros.evaluation.tracker_realism import main as realism

WALK = default_cmu_dir() / '131_01.bvh'
NOISE_M = 0.003


def _row(out, label):
    """The cells of the table row starting with ``label``."""
    line = next(line for line in out.splitlines() if line.startswith(f'| {label} |'))
    return [cell.strip() for cell in line.strip('|').split('|')][1:]


def _center(cell):
    return float(cell.split()[0])


@pytest.mark.skipif(not WALK.exists(), reason='CMU clips not present')
def test_table_sets_a_known_recording_beside_the_simulations(tmp_path, capsys):
    rng = np.random.default_rng(7)
    pose = np.array([0.1, 0.2, 2.5]) + np.arange(25)[:, None] * [0.01, 0.03, 0.002]
    frames = 900
    write_kinect_v2_csv(tmp_path / 'real_sensors' / 'kinect_v2_laban' / 'still.csv',
                        89810293609 + np.arange(frames) * 333333,
                        np.round(pose + rng.normal(0.0, NOISE_M, (frames, 25, 3)), 6),
                        np.full((frames, 25), 2))
    (tmp_path / 'cmu').mkdir()
    (tmp_path / 'cmu' / WALK.name).symlink_to(WALK)
    png = tmp_path / 'jitter.png'
    assert realism(['--data-dir', str(tmp_path), '--png', str(png)]) == 0
    out = capsys.readouterr().out
    header = _row(out.replace('| measure |', '| header |'), 'header')
    assert header[0] == 'Kinect v2 (1 rec.)' and header[1].startswith('sim: KINECT_V2 profile')
    real, profile, spread, old = (_center(c) for c in _row(out, 'jitter trunk, mm per axis'))
    assert real == pytest.approx(NOISE_M * 1e3, rel=0.05)
    ratios = [_center(c) for c in _row(out, 'd2/d1 ratio legs')]
    assert ratios[0] == pytest.approx(3.0, abs=0.15)  # the white noise written above
    assert ratios[1] == pytest.approx(3 - KINECT_V2_NOISE.correlation, abs=0.1)
    assert ratios[3] == pytest.approx(3.0, abs=0.1)  # JointNoise(): white
    assert old > spread > profile  # 1 cm everywhere; the spread is centred on the profile
    # The CMU table puts SpineBase and SpineShoulder on the hip and shoulder lines.
    assert [abs(float(c)) for c in _row(out, 'cmu/131_01.bvh -> ntu-25 (simulated views)')
            ] == [0.0, 0.0]
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_missing_data_is_a_clean_error(tmp_path, capsys):
    assert realism(['--data-dir', str(tmp_path)]) == 3
    assert 'no recordings' in capsys.readouterr().err
