"""The ROS-free inference core: buffering, resampling, validation, pose normalisation."""
import numpy as np
import pytest
from model_helpers import make_meta, small_config

from ngc_ros.core.frame_buffer import window_times
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore, infer_plans
from ngc_ros.data.body_frame import body_frame, cross3
from ngc_ros.data.interpolation import interpolate_frames
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner

MS = 1_000_000


def rotation_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skeleton(t: float) -> np.ndarray:
    """A 5-joint body: root, left hip (+y), right hip (-y), two moving joints."""
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.1, 1.0], [0.0, -0.1, 1.0],
                     [0.3 * np.sin(t), 0.0, 1.5], [0.1 * t, 0.2, 0.5]])


@pytest.fixture
def core(tiny_checkpoint):
    return PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint), CoreConfig(max_gap_s=0.2))


def feed(core, body_id, start_ns, count, period_ns, transform=lambda p: p, frame_id='cam'):
    verdicts = []
    for k in range(count):
        stamp = start_ns + k * period_ns
        verdicts.append(core.push(body_id, Frame(stamp, transform(skeleton(stamp * 1e-9)),
                                                 frame_id)))
    return verdicts


def test_window_times_end_at_the_newest_stamp():
    assert window_times(1_000 * MS, 3, 0.04).tolist() == [920 * MS, 960 * MS, 1_000 * MS]


def test_resample_is_linear_interpolation():
    stamps = np.array([0, 10, 30], dtype=np.int64)
    frames = np.array([0.0, 1.0, 5.0])[:, None, None] * np.ones((3, 2, 3))
    out = interpolate_frames(stamps, frames, np.array([0, 5, 10, 20, 30]))
    assert out[:, 0, 0].tolist() == [0.0, 0.5, 1.0, 3.0, 5.0]
    with pytest.raises(ValueError, match='outside'):
        interpolate_frames(stamps, frames, np.array([-1, 5]))


def test_no_prediction_until_the_window_is_covered_then_stamps_follow_dt(core):
    period = 33 * MS   # ~30 Hz tracker, model at 25 fps (dt 40 ms), tau 6 -> 200 ms
    feed(core, 0, 1_000 * MS, 6, period)
    assert core.step(0) is None and 0 < core.fill(0) < 1
    feed(core, 0, 1_000 * MS + 6 * period, 2, period)
    prediction = core.step(0)
    newest = 1_000 * MS + 7 * period
    assert prediction.stamp_ns == newest and prediction.frame_id == 'cam'
    assert prediction.future.shape == (4, 5, 3) and np.isfinite(prediction.future).all()
    assert prediction.future_stamps_ns.tolist() == [newest + k * 40 * MS for k in (1, 2, 3, 4)]
    # The body's first tick: the filtered label is the argmax of its filtered scores.
    assert prediction.label == prediction.class_names[np.argmax(prediction.filtered_scores)]
    assert prediction.scores.shape == (3,) and prediction.scores.sum() == pytest.approx(1.0)
    # The observed window is the 30 Hz stream resampled at 40 ms ending at the newest frame.
    times = (newest - np.arange(5, -1, -1) * 40 * MS) * 1e-9
    expected_joint4_x = 0.1 * times
    assert np.allclose(prediction.observed[:, 4, 0], expected_joint4_x, atol=1e-9)


def test_a_second_step_without_new_frames_reuses_the_prediction(core):
    feed(core, 0, 1_000 * MS, 10, 33 * MS)
    first = core.step(0)
    count = core.stats.inferences
    assert core.step(0) is first and core.stats.inferences == count


@pytest.mark.parametrize('joints,reason', [
    (np.zeros((0, 3)), 'empty'),
    (np.zeros((4, 3)), 'joint_count'),
    (np.full((5, 3), np.nan), 'non_finite'),
    (np.full((5, 3), np.inf), 'non_finite'),
    (np.full((5, 3), 1e4), 'absurd'),
])
def test_bad_frames_are_rejected_and_counted_without_touching_the_buffer(core, joints, reason):
    feed(core, 0, 1_000 * MS, 10, 33 * MS)
    before = core.step(0)
    verdict = core.push(0, Frame(2_000 * MS, joints, 'cam'))
    assert not verdict.accepted and verdict.reason == reason
    assert core.stats.rejected[reason] == 1
    assert core.step(0) is before   # nothing changed


def test_zero_stamp_is_rejected(core):
    verdict = core.push(0, Frame(0, skeleton(0.0), 'cam'))
    assert (verdict.accepted, verdict.reason) == (False, 'stamp_zero')


@pytest.mark.parametrize('stamp_offset_ns,frame_id,reason', [
    (-300 * MS, 'cam', 'stamp_backwards'),   # further back than max_gap_s (0.2 s)
    (500 * MS, 'cam', 'gap'),
    (33 * MS, 'other_cam', 'frame_id_changed'),
])
def test_stamp_and_frame_problems_reset_the_buffer_and_it_recovers(core, stamp_offset_ns,
                                                                   frame_id, reason):
    feed(core, 0, 1_000 * MS, 10, 33 * MS)
    newest = 1_000 * MS + 9 * 33 * MS
    assert core.step(0) is not None
    verdict = core.push(0, Frame(newest + stamp_offset_ns, skeleton(0.0), frame_id))
    assert verdict.accepted and verdict.reset and verdict.reason == reason
    assert core.stats.resets[reason] == 1
    assert core.step(0) is None          # refilling
    feed(core, 0, newest + stamp_offset_ns + 33 * MS, 8, 33 * MS, frame_id=frame_id)
    assert core.step(0) is not None      # recovered


def test_prediction_is_invariant_to_where_the_human_stands(core, tiny_checkpoint):
    other = PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint))
    rotation, shift = rotation_z(1.1), np.array([3.0, -2.0, 0.0])
    feed(core, 0, 1_000 * MS, 10, 33 * MS)
    feed(other, 0, 1_000 * MS, 10, 33 * MS, transform=lambda p: p @ rotation.T + shift)
    here, there = core.step(0), other.step(0)
    assert np.allclose(here.future @ rotation.T + shift, there.future, atol=1e-5)
    assert np.array_equal(here.label_path, there.label_path)


def test_body_frame_puts_the_hips_on_the_y_axis():
    window = (skeleton(0.3) @ rotation_z(0.7).T + [1.0, 2.0, 0.0])[None]
    frame = body_frame(window, (0, 1, 2), 'z', canonical_heading=True)
    local = frame.to_body(window[0])
    assert np.allclose(local[0], 0.0)
    assert np.allclose(local[1], [0.0, 0.1, 0.0]) and np.allclose(local[2], [0.0, -0.1, 0.0])
    assert np.allclose(frame.to_world(local), window[0])
    assert np.linalg.det(frame.rotation) == pytest.approx(1.0)


def test_cross3_is_np_cross_bit_for_bit():
    rng = np.random.default_rng(5)
    scales = 10.0 ** rng.integers(-8, 8, size=(2000, 2, 1))
    pairs = rng.normal(size=(2000, 2, 3)) * scales
    pairs[::2, 1] = (0.0, 0.0, 1.0)  # the gravity axis, as the body frame crosses it
    pairs[1, 0] = (-0.0, np.inf, np.nan)
    for a, b in pairs:
        assert cross3(a, b).tobytes() == np.cross(a, b).tobytes()


def test_bodies_are_buffered_separately_and_batched_steps_match_single_steps(core):
    feed(core, 1, 1_000 * MS, 10, 33 * MS)
    feed(core, 2, 1_000 * MS, 10, 33 * MS, transform=lambda p: p + [0.0, 0.0, 0.1])
    batched = core.step_many([1, 2])
    singles = [PredictorCore(core.runner, core.config) for _ in range(2)]
    feed(singles[0], 1, 1_000 * MS, 10, 33 * MS)
    feed(singles[1], 2, 1_000 * MS, 10, 33 * MS, transform=lambda p: p + [0.0, 0.0, 0.1])
    for prediction, single, body in zip(batched, singles, (1, 2), strict=True):
        assert prediction.body_id == body
        assert np.allclose(prediction.future, single.step(body).future, atol=1e-5)


@pytest.mark.parametrize('up_axis', ['x', 'y', 'z'])
def test_body_frame_is_z_up_whatever_the_input_gravity_axis(up_axis):
    z_up = skeleton(0.3) @ rotation_z(0.7).T
    k = 'xyz'.index(up_axis)
    moved = z_up[:, [(2 - k) % 3, (3 - k) % 3, (4 - k) % 3]]   # world z lands on up_axis
    assert np.allclose(moved[:, k], z_up[:, 2])
    for heading in (True, False):
        expected = body_frame(z_up[None], (0, 1, 2), 'z', heading).to_body(z_up)
        got = body_frame(moved[None], (0, 1, 2), up_axis, heading).to_body(moved)
        assert np.allclose(got[:, 2], expected[:, 2])    # height is always z
        if heading:
            assert np.allclose(got, expected)


def test_the_core_refuses_angle_checkpoints_and_unknown_axes(tmp_path):
    config = small_config()
    expmap = save_checkpoint(tmp_path / 'e.pt', NGCNet(config),
                             make_meta(config, representation='expmap'))
    with pytest.raises(ValueError, match="'expmap'"):
        PredictorCore(ModelRunner.from_checkpoint(expmap))
    positions = save_checkpoint(tmp_path / 'p.pt', NGCNet(config), make_meta(config))
    with pytest.raises(ValueError, match="up_axis"):
        PredictorCore(ModelRunner.from_checkpoint(positions), CoreConfig(up_axis='Z'))


def test_bodies_not_seen_for_a_while_are_forgotten(tiny_checkpoint):
    core = PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint),
                         CoreConfig(forget_after_s=1.0))
    feed(core, 7, 1_000 * MS, 10, 33 * MS)
    feed(core, 8, 1_500 * MS, 10, 33 * MS)
    assert core.bodies() == [7, 8]
    feed(core, 8, 2_500 * MS, 10, 33 * MS)   # body 8 goes on; 7 was last seen at 1.297 s
    assert core.bodies() == [8] and core.step(7) is None


def _stepped(core, ticks, period, prepare_all: bool, batch_size=None):
    """Predictions of body 0 for one frame per tick: stepped at once, or prepared ahead."""
    plans = []
    for k in range(ticks):
        stamp = 1_000 * MS + k * period
        core.push(0, Frame(stamp, skeleton(stamp * 1e-9), 'cam'))
        if prepare_all:
            plans.append(core.prepare([0]))
        else:
            plans.append(core.step(0))
    if not prepare_all:
        return plans
    outputs = infer_plans(core.runner, plans, batch_size)
    return [core.finish(plan, out)[0] for plan, out in zip(plans, outputs, strict=True)]


@pytest.mark.parametrize('batch_size', [1, 4, None])
def test_prepared_ticks_inferred_in_batches_equal_the_ticks_stepped_one_by_one(
        tiny_checkpoint, batch_size):
    make = lambda: PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint))  # noqa: E731
    one_by_one = _stepped(make(), 20, 33 * MS, prepare_all=False)
    ahead_core = make()
    ahead = _stepped(ahead_core, 20, 33 * MS, prepare_all=True, batch_size=batch_size)
    assert [p is None for p in ahead] == [p is None for p in one_by_one]
    pairs = [(a, b) for a, b in zip(ahead, one_by_one, strict=True) if b is not None]
    assert len(pairs) >= 10
    for got, want in pairs:
        # Stamped by the frame each step was prepared at, not the newest pushed since.
        assert got.stamp_ns == want.stamp_ns
        assert got.future_stamps_ns.tolist() == want.future_stamps_ns.tolist()
        assert got.label_path.tolist() == want.label_path.tolist()
        np.testing.assert_array_equal(got.observed, want.observed)
        if batch_size == 1:
            np.testing.assert_array_equal(got.future, want.future)
            np.testing.assert_array_equal(got.scores, want.scores)
        else:
            np.testing.assert_allclose(got.future, want.future, atol=1e-5, rtol=0)
            np.testing.assert_allclose(got.scores, want.scores, atol=1e-5, rtol=0)
    assert ahead_core.stats.inferences == len(pairs)
    # Only the newest prediction is cached: a step with no new frame returns it.
    assert ahead_core.step(0) is ahead[-1]


def test_a_prepared_step_of_an_earlier_filling_is_not_cached(tiny_checkpoint):
    core = PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint),
                         CoreConfig(max_gap_s=0.2))
    feed(core, 0, 1_000 * MS, 12, 33 * MS)
    plan = core.prepare([0])
    stamp = plan.todo[0].stamp_ns
    # Before the step finishes, a jump back beyond max_gap_s resets the buffer, and the
    # new filling comes up to the prepared stamp again (in steps short of max_gap_s).
    assert core.push(0, Frame(stamp - 600 * MS, skeleton(0.0), 'cam')).reset
    for back in (450, 300, 150, 0):
        assert core.push(0, Frame(stamp - back * MS, skeleton(0.0), 'cam')).accepted
    assert core.stats.resets == {'stamp_backwards': 1}
    prediction = core.finish(plan, infer_plans(core.runner, [plan])[0])[0]
    assert prediction.stamp_ns == stamp
    # The new filling's newest frame has that stamp, yet the old prediction is not served.
    inferences = core.stats.inferences
    assert core.step(0) is not prediction and core.stats.inferences == inferences + 1


def test_a_plan_is_never_split_across_network_calls(tiny_checkpoint):
    """Batch size 1 still infers all bodies of a step together, as the live node does."""
    make = lambda: PredictorCore(ModelRunner.from_checkpoint(tiny_checkpoint))  # noqa: E731
    together, ahead = make(), make()
    plans, want = [], []
    for k in range(15):
        stamp = 1_000 * MS + k * 33 * MS
        for core in (together, ahead):
            for body in (0, 1):
                core.push(body, Frame(stamp, skeleton(stamp * 1e-9 + body), 'cam'))
        want.append(together.step_many([0, 1]))
        plans.append(ahead.prepare([0, 1]))
    outputs = infer_plans(ahead.runner, plans, batch_size=1)
    got = [ahead.finish(plan, out) for plan, out in zip(plans, outputs, strict=True)]
    compared = 0
    for got_step, want_step in zip(got, want, strict=True):
        for g, w in zip(got_step, want_step, strict=True):
            assert (g is None) == (w is None)
            if w is not None:
                np.testing.assert_array_equal(g.future, w.future)
                np.testing.assert_array_equal(g.scores, w.scores)
                compared += 1
    assert compared >= 10
