"""Input frame conventions: up axis and handedness turned into REP-103 for the body frame.

The same real motion (CMU 131_01), expressed in a camera optical frame, a Kinect-style
y-up frame or a left-handed Unity/Unreal frame, must give the core the same prediction,
returned in the frame it came in; an NTU RGB+D file read raw (Kinect camera space, y up)
must predict what the same file read through the dataset loader (z up) predicts.
"""
from __future__ import annotations

import numpy as np
import pytest
from bag_helpers import write_ntu_checkpoint

from ngc_ros.core.frame_convention import HANDEDNESS, UP_AXES, to_z_up
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.data import ntu
from ngc_ros.data.body_frame import body_frame, input_body_frame
from ngc_ros.data.cmu_clips import default_cmu_dir, load_clip
from ngc_ros.data.datasets import load_motion
from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.model.runner import ModelRunner

WALK = default_cmu_dir() / '131_01.bvh'
needs_cmu = pytest.mark.skipif(not WALK.exists(), reason='CMU clips not present')
PERIOD_NS = 40_000_000
START_NS = 5_000_000_000


def test_the_optical_frame_is_reps_optical_rotation():
    # x forward <- z, y left <- -x, z up <- -y (REP-103, suffix _optical).
    np.testing.assert_array_equal(to_z_up('-y'), [[0, 0, 1], [-1, 0, 0], [0, -1, 0]])


@pytest.mark.parametrize('handedness', HANDEDNESS)
@pytest.mark.parametrize('up_axis', UP_AXES)
def test_every_convention_puts_up_on_z_and_mirrors_only_left_handed_frames(up_axis, handedness):
    matrix = to_z_up(up_axis, handedness)
    np.testing.assert_array_equal(matrix @ matrix.T, np.eye(3))
    assert np.linalg.det(matrix) == pytest.approx(1.0 if handedness == 'right' else -1.0)
    up = np.zeros(3)
    up['xyz'.index(up_axis[-1])] = -1.0 if up_axis.startswith('-') else 1.0
    np.testing.assert_array_equal(matrix @ up, [0, 0, 1])


@pytest.mark.parametrize('up_axis', ['x', 'y', 'z'])
def test_unsigned_axes_keep_the_permutation_the_body_frame_always_used(up_axis):
    window = np.random.default_rng(1).normal(size=(3, 6, 3))
    old = body_frame(window, (0, 1, 2), up_axis, canonical_heading=False)
    new = input_body_frame(window, (0, 1, 2), to_z_up(up_axis), canonical_heading=False)
    np.testing.assert_array_equal(new.rotation, old.rotation)
    np.testing.assert_array_equal(new.origin, old.origin)


def test_unknown_conventions_are_refused():
    with pytest.raises(ValueError, match='up_axis must be one of'):
        to_z_up('+y')
    with pytest.raises(ValueError, match='handedness must be one of'):
        to_z_up('z', 'ambi')


@pytest.fixture(scope='module')
def runner(tmp_path_factory):
    return ModelRunner.from_checkpoint(write_ntu_checkpoint(tmp_path_factory.mktemp('m') / 'n.pt'))


@pytest.fixture(scope='module')
def walk() -> np.ndarray:
    """12 frames of the real walk at the model's 25 fps, ntu-25, REP-103 (z up), metres."""
    if not WALK.exists():
        pytest.skip('CMU clips not present')
    return load_clip(WALK, target_fps=25.0, target_layout='ntu-25').positions[100:112]


def predict(runner: ModelRunner, frames: np.ndarray, **config) -> np.ndarray:
    """The core's future (H, 25, 3) after the frames, in the frames' own coordinates."""
    core = PredictorCore(runner, CoreConfig(**config))
    for i, joints in enumerate(frames):
        assert core.push(0, Frame(START_NS + i * PERIOD_NS, joints, 'camera')).accepted
    return core.step(0).future


@needs_cmu
@pytest.mark.parametrize(('up_axis', 'handedness'), [
    ('-y', 'right'),   # camera optical frame: OpenCV, MediaPipe, ZED IMAGE, Azure Kinect
    ('y', 'right'),    # Kinect v2 camera space, OpenGL
    ('y', 'left'),     # Unity, ZED LEFT_HANDED_Y_UP
    ('z', 'left'),     # Unreal, ZED LEFT_HANDED_Z_UP
    ('-x', 'right'),
])
def test_the_same_motion_in_another_frame_gives_the_same_prediction(runner, walk, up_axis,
                                                                      handedness):
    matrix = to_z_up(up_axis, handedness)
    expected = predict(runner, walk)
    moved = walk @ matrix   # each point p as C^T p: the motion in that input frame
    got = predict(runner, moved, up_axis=up_axis, handedness=handedness)
    np.testing.assert_allclose(got @ matrix.T, expected, atol=1e-5)
    # Told nothing, the core sees the person lying down (or mirrored): another prediction.
    assert np.abs(predict(runner, moved) @ matrix.T - expected).max() > 1e-3


def _ntu_file(path, joints_camera: np.ndarray) -> None:
    """An NTU RGB+D ``.skeleton`` file of one body, joints in Kinect camera space."""
    lines = [str(len(joints_camera))]
    for frame in joints_camera:
        lines += ['1', '72057594037931101 0 1 1 1 1 0 0.02 0.05 2', '25']
        lines += [f'{x:.7f} {y:.7f} {z:.7f} 277 191 1036 519 -0.2 0.05 0.96 -0.12 2'
                  for x, y, z in frame]
    path.write_text('\n'.join(lines) + '\n')


@needs_cmu
def test_an_ntu_recording_read_raw_with_y_up_predicts_as_read_z_up(runner, walk, tmp_path):
    # Kinect camera space: x to the sensor's left, y up, z away from the sensor. A sensor
    # at the origin looking along +x of the REP-103 walk sees it as (y, z, x).
    path = tmp_path / 'S001C001P001R001A008.skeleton'
    _ntu_file(path, walk[..., [1, 2, 0]] + [0.0, 0.0, 3.0])
    raw = ntu.read_skeleton(path, max_bodies=1).joints[:, 0]   # (T, 25, 3), camera space
    loaded = load_motion(path, 'ntu').positions[:, 0]           # the loader's z-up frames
    np.testing.assert_allclose(y_up_to_z_up(raw), loaded)
    np.testing.assert_allclose(y_up_to_z_up(predict(runner, raw, up_axis='y')),
                               predict(runner, loaded), atol=1e-5)
