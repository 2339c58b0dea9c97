"""The core's defences against input that looks like a pose but is none, and its bounds.

Untracked bodies (zeros, one point), stamps no output can carry, stamps that creep
forward so slowly that no frame ever ages out, and trackers that hand out ever new
body ids: each is rejected or bounded, and counted.
"""
import tracemalloc

import numpy as np
import pytest

from msg_adapters.stamps import MAX_STAMP_NS, NS_PER_S
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.model.runner import ModelRunner

MS = 1_000_000
START_NS = 1_000 * NS_PER_S


def pose(t: float) -> np.ndarray:
    """A 5-joint body about a metre tall, moving a little."""
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.15, 1.0], [0.0, -0.15, 1.0],
                     [0.3 * np.sin(t), 0.0, 1.6], [0.1, 0.2, 0.1]])


@pytest.fixture
def runner(tiny_checkpoint):
    return ModelRunner.from_checkpoint(tiny_checkpoint)


def fill(core: PredictorCore, body_id: int = 0, start_ns: int = START_NS, count: int = 10,
         period_ns: int = 33 * MS) -> int:
    """Push ``count`` good frames; return the stamp of the last one."""
    stamp = start_ns
    for k in range(count):
        stamp = start_ns + k * period_ns
        assert core.push(body_id, Frame(stamp, pose(stamp / NS_PER_S), 'cam')).accepted
    return stamp


def _zeros(joints: np.ndarray) -> np.ndarray:
    return np.zeros_like(joints)


def _mostly_zeros(joints: np.ndarray) -> np.ndarray:
    joints[:3] = 0.0          # 3 of 5 joints "not tracked"
    return joints


def _one_point(joints: np.ndarray) -> np.ndarray:
    return np.tile([0.8, -0.3, 1.1], (len(joints), 1)) + 1e-4 * joints


@pytest.mark.parametrize('untrack', [_zeros, _mostly_zeros, _one_point])
def test_a_lost_body_is_rejected_as_untracked_and_leaves_the_buffer_alone(runner, untrack):
    core = PredictorCore(runner)
    newest = fill(core)
    before = core.step(0)
    assert before is not None
    verdict = core.push(0, Frame(newest + 33 * MS, untrack(pose(0.0)), 'cam'))
    assert (verdict.accepted, verdict.reason) == (False, 'untracked')
    assert core.stats.rejected['untracked'] == 1
    assert core.step(0) is before


def test_a_pose_with_one_joint_at_the_origin_is_still_a_pose(runner):
    core = PredictorCore(runner)
    joints = pose(0.0)
    joints[4] = 0.0
    assert core.push(0, Frame(START_NS, joints, 'cam')).accepted


@pytest.mark.parametrize('stamp_ns,stamp_valid', [
    (START_NS, False),                  # nanosec >= 1e9 in the message
    (MAX_STAMP_NS, True),               # the last stamp a Time can hold ...
    (MAX_STAMP_NS - 50 * MS, True),     # ... or one whose prediction would pass it
])
def test_stamps_the_outputs_cannot_carry_are_rejected(runner, stamp_ns, stamp_valid):
    core = PredictorCore(runner, CoreConfig(max_stamp_ns=MAX_STAMP_NS))
    verdict = core.push(0, Frame(stamp_ns, pose(0.0), 'cam', stamp_valid))
    assert (verdict.accepted, verdict.reason) == (False, 'stamp_invalid')
    assert core.stats.rejected['stamp_invalid'] == 1 and core.bodies() == []


def test_the_latest_stamp_whose_prediction_fits_is_accepted(runner):
    core = PredictorCore(runner, CoreConfig(max_stamp_ns=MAX_STAMP_NS))
    horizon_ns = round(core.horizon * core.dt_s * NS_PER_S)
    newest = fill(core, start_ns=MAX_STAMP_NS - horizon_ns - 9 * 33 * MS)
    prediction = core.step(0)
    assert prediction is not None and prediction.future_stamps_ns[-1] <= MAX_STAMP_NS
    assert newest == MAX_STAMP_NS - horizon_ns


def _core_memory(core: PredictorCore, frames: int, start_ns: int) -> int:
    """Bytes allocated by pushing ``frames`` frames 1 µs apart from ``start_ns``."""
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        fill(core, start_ns=start_ns, count=frames, period_ns=1_000)
        return tracemalloc.get_traced_memory()[0] - start
    finally:
        tracemalloc.stop()


def test_creeping_stamps_cannot_grow_a_buffer_beyond_its_capacity(runner):
    core = PredictorCore(runner)
    # tau 6 at 40 ms: a 0.2 s window; three of them at 500 Hz, plus the two edge frames.
    assert core.buffer_capacity == 3 * 100 + 2
    fill(core, count=3 * core.buffer_capacity, period_ns=1_000)  # 1 µs apart
    assert core.buffered_frames(0) == core.buffer_capacity
    assert core.stats.overflow_frames == 2 * core.buffer_capacity
    assert core.step(0) is None           # 0.9 ms of stamps: no window to predict from
    small = _core_memory(core, 2_000, START_NS + 10 * NS_PER_S)
    large = _core_memory(core, 20_000, START_NS + 20 * NS_PER_S)  # after a gap: no stamp late
    assert large < small + 64 * 1024      # flat, not ten times more


def test_a_real_stream_never_reaches_the_capacity(runner):
    core = PredictorCore(runner)
    fill(core, count=2_000, period_ns=round(NS_PER_S / 480))   # 480 Hz for 4 s
    assert core.stats.overflow_frames == 0 and core.step(0) is not None


def test_body_id_churn_plateaus(runner):
    """Ever new ids, some at once, some over time: the tables stay bounded."""
    core = PredictorCore(runner, CoreConfig(max_bodies=8, forget_after_s=1.0))
    sizes = []
    for k in range(400):                    # 400 ids, 10 per second, each seen 5 frames
        for j in range(5):
            stamp = START_NS + k * 100 * MS + j * 20 * MS
            core.push(k, Frame(stamp, pose(stamp / NS_PER_S), 'cam'))
        core.step(k)
        sizes.append(len(core.bodies()))
    assert max(sizes) <= 8 and sizes[-50:] == [sizes[-1]] * 50
    for body_id in range(1_000, 1_040):     # 40 new ids in one instant
        core.push(body_id, Frame(START_NS + 41 * NS_PER_S, pose(0.0), 'cam'))
    assert len(core.bodies()) == 8 and core.bodies() == list(range(1_032, 1_040))
    assert core.stats.evicted_bodies >= 32
