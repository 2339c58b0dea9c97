"""The body's travel over the floor, the label filter's witness of a walk: its equation,
and the core measuring it on each tick's window and acting on it."""
from __future__ import annotations

import numpy as np
import pytest
import torch
from model_helpers import make_meta, small_config

from ngc_ros.core.frame_convention import to_z_up
from ngc_ros.core.pelvis_travel import floor_speed
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore, StepPlan
from ngc_ros.data.taxonomy import WALKING
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import Inference, ModelRunner

MS = 1_000_000
PERIOD_NS = 33 * MS


def test_floor_speed_is_the_roots_floor_displacement_over_the_windows_time():
    """y up (Kinect camera space): the floor is x-z, the vertical y does not count."""
    window = np.zeros((10, 3, 3))
    window[:, 1] = 5.0                                           # another joint: ignored
    steps = np.arange(10)[:, None]
    window[:, 0] = steps * np.array([0.024, 0.1, 0.032])         # 0.04 m per frame on x-z
    assert floor_speed(window, 0, to_z_up('y'), 0.04) == pytest.approx(1.0)
    # the same numbers read z up: the floor is x-y
    assert floor_speed(window, 0, to_z_up('z'), 0.04) == pytest.approx(
        np.hypot(0.024, 0.1) / 0.04)


def test_floor_speed_is_nan_where_it_cannot_be_known():
    assert np.isnan(floor_speed(np.zeros((1, 3, 3)), 0, np.eye(3), 0.04))
    window = np.zeros((4, 3, 3))
    window[0, 0, 0] = np.nan
    assert np.isnan(floor_speed(window, 0, np.eye(3), 0.04))


def body(t: float, speed: float) -> np.ndarray:
    """A 5-joint body (root, two hips, two more) carried along x at ``speed`` m/s, up z."""
    rest = np.array([[0.0, 0.0, 1.0], [0.0, 0.1, 1.0], [0.0, -0.1, 1.0],
                     [0.1, 0.0, 1.5], [0.0, 0.2, 0.5]])
    return rest + np.array([speed * t, 0.0, 0.0])


@pytest.fixture
def core_with_walking(tmp_path):
    """A core whose model's classes are (standing, walking, sitting)."""
    def make(**config) -> PredictorCore:
        torch.manual_seed(0)
        net_config = small_config()
        path = save_checkpoint(tmp_path / 'm.pt', NGCNet(net_config).eval(),
                               make_meta(net_config, class_names=('standing', WALKING,
                                                                  'sitting')))
        return PredictorCore(ModelRunner.from_checkpoint(path), CoreConfig(**config))
    return make


def walking_after(first_ns: int):
    """The network's answer with the scores of ``standing`` before ``first_ns`` and of
    ``walking`` from then on (the futures are not looked at)."""
    def answer(core: PredictorCore, plan: StepPlan) -> Inference | None:
        if not plan.todo:
            return None
        c = core.runner.meta.config
        scores = [[0.05, 0.9, 0.05] if p.stamp_ns >= first_ns else [0.9, 0.05, 0.05]
                  for p in plan.todo]
        rows = len(plan.todo)
        return Inference(np.zeros((rows, c.horizon, c.num_joints, 3)),
                         np.zeros((rows, c.tau), np.int64), np.array(scores))
    return answer


def labels_of(core: PredictorCore, speed: float, frames: int = 40) -> list:
    """Body 0 at 30 Hz travelling at ``speed``, the network saying walking from frame 20."""
    answer = walking_after(20 * PERIOD_NS)
    out = []
    for k in range(frames):
        core.push(0, Frame(k * PERIOD_NS, body(k * PERIOD_NS * 1e-9, speed), 'cam'))
        plan = core.prepare([0])
        prediction = core.finish(plan, answer(core, plan))[0]
        if prediction is not None:
            out.append(prediction)
    return out


@pytest.mark.parametrize('speed', [0.0, 0.4, 1.3])
def test_each_prediction_carries_the_travel_of_its_window(core_with_walking, speed):
    made = labels_of(core_with_walking(), speed)
    assert len(made) > 20
    for p in made:
        assert p.travel_mps == pytest.approx(
            floor_speed(p.observed, 0, np.eye(3), p.dt_s)) == pytest.approx(speed, abs=1e-9)


def test_a_travelling_body_is_walking_at_once_a_still_one_after_the_dwell(core_with_walking):
    walk_from = 20 * PERIOD_NS
    travelling = labels_of(core_with_walking(label_dwell_s=0.5, label_travel_speed=0.5), 1.0)
    first = next(p.stamp_ns for p in travelling if p.label == WALKING)
    leads = next(p.stamp_ns for p in travelling
                 if p.class_names[int(np.argmax(p.filtered_scores))] == WALKING)
    assert walk_from <= leads == first < walk_from + 100 * MS   # as soon as walking leads
    still = labels_of(core_with_walking(label_dwell_s=0.5, label_travel_speed=0.5), 0.3)
    first = next(p.stamp_ns for p in still if p.label == WALKING)
    assert first >= walk_from + 500 * MS                        # the dwell
    off = labels_of(core_with_walking(label_dwell_s=0.5), 1.0)  # travel_speed 0: never
    assert next(p.stamp_ns for p in off if p.label == WALKING) >= walk_from + 500 * MS


@pytest.mark.parametrize(('moving', 'speed'), [((0.0, 1.0, 0.0), 0.0),   # up and down
                                               ((0.6, 0.0, 0.8), 1.0)])  # over the floor
def test_the_core_measures_travel_on_the_floor_of_the_inputs_own_frame(core_with_walking,
                                                                       moving, speed):
    """y up (Kinect camera space): the core turns the window z-up before it measures."""
    core = core_with_walking(up_axis='y')
    rest = body(0.0, 0.0)[:, [0, 2, 1]]                          # the body stood up in y
    made = []
    for k in range(30):
        core.push(0, Frame(k * PERIOD_NS, rest + k * PERIOD_NS * 1e-9 * np.array(moving),
                           'cam'))
        plan = core.prepare([0])
        made.append(core.finish(plan, walking_after(0)(core, plan))[0])
    travels = [p.travel_mps for p in made if p is not None]
    assert len(travels) > 10 and np.allclose(travels, speed, atol=1e-9)
