"""Readers of real body-tracker recordings: the published layouts, their quirks, their errors.

Small files are written in the exact layouts of shared/data/real_sensors (sensor_files.py)
with values chosen here; the real recordings are checked against their README when present.
"""
from __future__ import annotations

import numpy as np
import pytest
from sensor_files import (
    REAL_SENSORS,
    azure_header,
    azure_line,
    kinect_v2_line,
    write_azure_csv,
    write_kinect_v2_csv,
)

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.motion_text import MotionFileError
from ngc_ros.data.real_sensors import (
    load_real_sensors,
    nominal_period_s,
    read_azure_kinect_csv,
    read_kinect_v2_csv,
)

#: Kinect v2 stamps in 100 ns ticks: 33.3 ms steps with jitter, one frame lost (66.7 ms).
TICKS = [89810293609, 89810626942, 89810960276, 89811627000, 89811960300]
NTU = get_layout('ntu-25').joint_names


def _kinect_frames(count=len(TICKS)):
    """Frames whose every coordinate is distinct: joint j at (j/100, 1 + f/10, 2.5 + j/1000)."""
    joints = np.arange(25)
    return np.stack([np.column_stack([joints / 100, np.full(25, 1 + f / 10),
                                      2.5 + joints / 1000]) for f in range(count)])


def _states():
    states = np.full((len(TICKS), 25), 2)
    states[2, NTU.index('HandTipLeft')] = 1
    states[3, NTU.index('FootRight')] = 0
    return states


@pytest.mark.parametrize('trailing_comma', [True, False])
def test_kinect_v2_csv_values_stamps_and_states(tmp_path, trailing_comma):
    path = write_kinect_v2_csv(tmp_path / 'kinect_v2_laban' / 'Ges07_test.csv', TICKS,
                               _kinect_frames(), _states(), trailing_comma)
    recording = read_kinect_v2_csv(path)
    assert recording.name == 'kinect_v2_laban/Ges07_test'
    np.testing.assert_allclose(recording.stamps_s, (np.array(TICKS) - TICKS[0]) / 1e7,
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(recording.positions, _kinect_frames(), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(recording.confidence, _states())
    assert (recording.layout, recording.up_axis, recording.tracked_levels) == ('ntu-25', 'y',
                                                                               (2,))
    assert nominal_period_s(recording.stamps_s) == pytest.approx(0.0333334, abs=1e-6)


def test_kinect_v2_crlf_and_blank_lines_are_read(tmp_path):
    lines = [kinect_v2_line(t, p, s) for t, p, s in zip(TICKS, _kinect_frames(), _states(),
                                                        strict=True)]
    path = tmp_path / 'joints.csv'
    path.write_bytes(('\r\n'.join(lines) + '\r\n\r\n').encode())
    assert read_kinect_v2_csv(path).positions.shape == (len(TICKS), 25, 3)


def _bad_kinect(tmp_path, line, replace):
    """The test file with ``replace(text)`` as its 1-based ``line``."""
    lines = [kinect_v2_line(t, p, s) for t, p, s in zip(TICKS, _kinect_frames(), _states(),
                                                        strict=True)]
    lines[line - 1] = replace(lines[line - 1])
    path = tmp_path / 'bad.csv'
    path.write_text('\n'.join(lines) + '\n')
    return path


@pytest.mark.parametrize(('line', 'replace', 'message'), [
    (3, lambda text: text.rsplit(',', 3)[0] + ',', r'bad\.csv:3: expected 101 \',\'-separated '
                                                   r'values, found 99'),
    (2, lambda text: text.replace('2.5', 'abc', 1), r'bad\.csv:2: column 4 is \'abc\''),
    (4, lambda text: text.replace(',2.5,', ',nan,', 1), r'bad\.csv:4: column 4 is \'nan\''),
    (5, lambda text: text[:-2] + '3,', r'bad\.csv:5: joint 24 \(ThumbRight\) has tracking state 3'),
    (4, lambda text: str(TICKS[2]) + text[len(str(TICKS[3])):],
     r'bad\.csv:4: timestamp 89810960276 does not follow .* \(line 3\)'),
])
def test_kinect_v2_bad_lines_name_file_and_line(tmp_path, line, replace, message):
    with pytest.raises(MotionFileError, match=message):
        read_kinect_v2_csv(_bad_kinect(tmp_path, line, replace))


def test_missing_and_empty_files(tmp_path):
    with pytest.raises(FileNotFoundError, match='recording not found'):
        read_kinect_v2_csv(tmp_path / 'absent.csv')
    (tmp_path / 'empty.csv').write_text('\n')
    with pytest.raises(MotionFileError, match='empty.csv: no frames'):
        read_kinect_v2_csv(tmp_path / 'empty.csv')
    (tmp_path / 'header_only.csv').write_text(azure_header() + '\n')
    with pytest.raises(MotionFileError, match='a header but no frames'):
        read_azure_kinect_csv(tmp_path / 'header_only.csv')
    with pytest.raises(FileNotFoundError, match='no recordings'):
        load_real_sensors(tmp_path)


def _azure_body(frame, body):
    """(32, 3) mm: joint j at (10 j + body, -500 - frame, 2000 + j)."""
    joints = np.arange(32)
    return np.column_stack([10.0 * joints + body, np.full(32, -500.0 - frame), 2000.0 + joints])


def _two_bodies(tmp_path):
    """Body 3 on four frames, body 8 on the middle two (same stamps, its own lines)."""
    confidence = [2] * 32
    lines = []
    for frame, stamp in enumerate([333500, 366888, 400211, 433555]):
        lines.append(azure_line(stamp, 3, _azure_body(frame, 3), confidence))
        if frame in (1, 2):
            lines.append(azure_line(stamp, 8, _azure_body(frame, 8), [1] + [3] * 31))
    return write_azure_csv(tmp_path / 'azure_kinect' / 'azure_positions.csv', lines)


def test_azure_kinect_csv_keeps_the_most_seen_body_in_metres(tmp_path):
    recording = read_azure_kinect_csv(_two_bodies(tmp_path))
    assert recording.name == 'azure_kinect/azure_positions body 3'
    np.testing.assert_allclose(recording.stamps_s, [0.0, 0.033388, 0.066711, 0.100055],
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(recording.positions,
                               np.stack([_azure_body(f, 3) for f in range(4)]) / 1000,
                               rtol=0, atol=1e-12)
    assert recording.confidence.shape == (4, 32) and np.all(recording.confidence == 2)
    assert (recording.layout, recording.up_axis, recording.tracked_levels) == ('k4abt-32', '-y',
                                                                               (2, 3))


def test_azure_kinect_other_body_and_unknown_body(tmp_path):
    path = _two_bodies(tmp_path)
    other = read_azure_kinect_csv(path, body=8)
    assert len(other.stamps_s) == 2
    np.testing.assert_allclose(other.positions[0], _azure_body(1, 8) / 1000, rtol=0, atol=1e-12)
    assert other.confidence[0, 0] == 1 and other.confidence[0, 1] == 3
    with pytest.raises(MotionFileError, match='no body 5; the file has bodies 3, 8'):
        read_azure_kinect_csv(path, body=5)


@pytest.mark.parametrize(('edit', 'message'), [
    (lambda lines: [lines[0].replace('PELVIS (c)', 'PELVIS (w)'), *lines[1:]],
     r"positions\.csv:1: column 3 of the header is 'PELVIS \(w\)'"),
    (lambda lines: [lines[0], lines[1], lines[1]],
     r'positions\.csv:3: timestamp 333500 does not follow'),
    (lambda lines: [lines[0], lines[1].replace(';3;', ';3.5;', 1)],
     r'positions\.csv:2: body index 3.5 is not an integer'),
    (lambda lines: [lines[0], lines[1] + ';7'],
     r"positions\.csv:2: expected 130 ';'-separated values, found 131"),
])
def test_azure_kinect_bad_files_name_file_and_line(tmp_path, edit, message):
    path = tmp_path / 'azure_positions.csv'
    lines = [azure_header(), azure_line(333500, 3, _azure_body(0, 3), [2] * 32)]
    path.write_text('\n'.join(edit(lines)) + '\n')
    with pytest.raises(MotionFileError, match=message):
        read_azure_kinect_csv(path)


def test_load_real_sensors_orders_kinect_files_then_azure(tmp_path):
    for name in ('b.csv', 'a.csv'):
        write_kinect_v2_csv(tmp_path / 'kinect_v2_laban' / name, TICKS, _kinect_frames(),
                            _states())
    _two_bodies(tmp_path)
    names = [r.name for r in load_real_sensors(tmp_path)]
    assert names == ['kinect_v2_laban/a', 'kinect_v2_laban/b',
                     'azure_kinect/azure_positions body 3']


# --- the real recordings ----------------------------------------------------------------

#: README table: exact frame counts, and the approximate ones ('~160') with their value.
EXACT_FRAMES = {'Ges01_wavehand': 154, 'Ges04_comehere': 172, 'KinectReader_joints': 371,
                'azure_positions': 1105}
ABOUT_FRAMES = {'Ges02_balancinghands': 160, 'Ges03_drawlines': 210, 'Ges05_demopoint': 190,
                'Ges06_chickenwing': 160}


@pytest.fixture(scope='module')
def real_recordings():
    if not REAL_SENSORS.is_dir():
        pytest.skip(f'{REAL_SENSORS} is not present')
    return {r.name.split('/')[1]: r for r in load_real_sensors(REAL_SENSORS)}


def test_real_recordings_have_the_readme_frame_counts(real_recordings):
    assert set(real_recordings) == set(EXACT_FRAMES) | set(ABOUT_FRAMES)
    for name, frames in EXACT_FRAMES.items():
        assert len(real_recordings[name].stamps_s) == frames, name
    for name, frames in ABOUT_FRAMES.items():
        assert abs(len(real_recordings[name].stamps_s) - frames) <= 0.05 * frames, name


def test_real_recordings_are_30_hz_standing_people(real_recordings):
    for name, recording in real_recordings.items():
        assert nominal_period_s(recording.stamps_s) == pytest.approx(1 / 30, rel=0.02), name
        assert np.all(np.diff(recording.stamps_s) > 0)
        names = get_layout(recording.layout).joint_names
        base, head = (names.index(n) for n in (('SpineBase', 'Head') if recording.layout
                                               == 'ntu-25' else ('PELVIS', 'HEAD')))
        up = 1.0 if recording.up_axis == 'y' else -1.0
        height = np.median(up * (recording.positions[:, head, 1]
                                 - recording.positions[:, base, 1]))
        assert 0.4 < height < 0.9, name  # pelvis to head of an adult, metres, along up
        depth = np.median(recording.positions[:, base, 2])
        assert 0.8 < depth < 4.5, name  # metres in front of the camera
        assert set(np.unique(recording.confidence)) <= {0, 1, 2, 3}
        assert np.mean(np.isin(recording.confidence, recording.tracked_levels)) > 0.6, name
