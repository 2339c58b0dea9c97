"""How the bounds' coverage is measured: the tally per recording, the warm-up, and the
recordings with their noise doubled."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.core.predictor_core import Prediction
from ngc_ros.data.real_sensors import SensorRecording
from ngc_ros.evaluation.bound_benchmark import with_doubled_noise
from ngc_ros.evaluation.bound_coverage import BoundCoverage, BoundTally
from ngc_ros.evaluation.tracker_measures import WINDOW_FRAMES, detrending

H, N = 3, 4


def prediction(future: np.ndarray, bounds: np.ndarray,
               observed: np.ndarray | None = None) -> Prediction:
    """A prediction with nothing but its future, bounds and observed window meaning
    anything (still joints unless ``observed`` is given)."""
    observed = np.zeros((2, N, 3)) if observed is None else observed
    return Prediction(0, 1, 'cam', 0.04, tuple(f'j{i}' for i in range(N)), observed,
                      future, np.arange(1, H + 1), np.zeros(2, dtype=int), 'c0', ('c0',),
                      np.ones(1), np.ones(1), bounds=bounds)


def test_the_tally_counts_each_radius_kind_after_the_warm_up_only():
    offline = np.full((H, N), 0.1)
    tally = BoundTally(offline, 0.9, warmup_s=1.0)
    target = np.zeros((H, N, 3))
    future = np.zeros((H, N, 3))
    future[:, :, 0] = 0.05                        # every joint 5 cm off
    online = np.full((H, N), 0.02)
    online[:, 0] = 0.5                            # online covers joint 0 only
    ok = np.array([True, True, False])            # the last step's instant is not scored
    tally.add(prediction(future, online), target, ok, elapsed_s=0.5)    # warm-up
    tally.add(prediction(future, online), target, ok, elapsed_s=1.5)
    coverage = tally.coverage()
    after, whole = coverage.after_warmup, coverage.whole
    assert after.scored.tolist() == [N, N, 0] and whole.scored.tolist() == [2 * N, 2 * N, 0]
    np.testing.assert_allclose(after.share('offline_hits')[:2], 1.0)
    np.testing.assert_allclose(after.share('online_hits')[:2], 1 / N)
    np.testing.assert_allclose(after.share('online_radius_m')[:2], (0.5 + 3 * 0.02) / N)
    assert np.isnan(after.share('online_hits')[2])
    pooled = BoundCoverage.pooled([coverage, coverage])
    np.testing.assert_array_equal(pooled.whole.scored, 2 * whole.scored)
    assert coverage.record()['after_warmup']['offline_coverage'][:2] == [1.0, 1.0]


def test_moving_joints_are_counted_apart_and_the_offline_radius_follows_the_scale():
    spread = ((0.01, 0.1),) * H                   # scale 0.01 + 0.1 * speed
    tally = BoundTally(np.full((H, N), 2.0), 0.9, warmup_s=0.0, spread=spread)
    observed = np.zeros((2, N, 3))
    observed[-1, 1, 0] = 0.04                     # joint 1 at 1 m/s (> 0.5), the rest still
    future = np.zeros((H, N, 3))
    future[:, :, 0] = 0.1                         # every joint 10 cm off
    online = np.full((H, N), 0.05)
    online[:, 1] = 0.2                            # online covers the moving joint only
    tally.add(prediction(future, online, observed), np.zeros((H, N, 3)), np.ones(H, bool), 1.0)
    after = tally.coverage().after_warmup
    assert after.moving_scored.tolist() == [1] * H and after.scored.tolist() == [N] * H
    np.testing.assert_allclose(after.share('moving_online_hits'), 1.0)
    np.testing.assert_allclose(after.share('online_hits'), 1 / N)
    np.testing.assert_allclose(after.share('moving_online_radius_m'), 0.2)
    # offline: 2 x (0.01 + 0.1 v): 0.22 m for the moving joint (covers 0.1), 0.02 m else
    np.testing.assert_allclose(after.share('offline_hits'), 1 / N)
    np.testing.assert_allclose(after.share('offline_radius_m'), (0.22 + 3 * 0.02) / N)


def recording(positions: np.ndarray) -> SensorRecording:
    frames = len(positions)
    return SensorRecording('test/rec', np.arange(frames) / 30.0, positions,
                           np.full(positions.shape[:2], 2), 'ntu-25', 'y', (2,))


def test_doubling_the_noise_leaves_motion_a_quadratic_follows_and_doubles_white_noise():
    t = np.arange(300) / 30.0
    quadratic = (0.3 * t ** 2 - t)[:, None, None] * np.ones((1, 25, 3))
    np.testing.assert_allclose(with_doubled_noise(recording(quadratic)).positions, quadratic,
                               atol=1e-9)
    noise = np.random.default_rng(0).normal(0.0, 0.001, (3000, 25, 3))
    doubled = with_doubled_noise(recording(noise))
    assert doubled.name == 'test/rec (noise doubled)'
    # away from the ends each frame is row c of (I + (I - H)) n: white noise grows by
    # that row's norm (H the quadratic fit's hat matrix over the window)
    growth = np.linalg.norm((np.eye(WINDOW_FRAMES) + detrending())[WINDOW_FRAMES // 2])
    inner = slice(WINDOW_FRAMES, -WINDOW_FRAMES)
    assert np.std(doubled.positions[inner]) / np.std(noise[inner]) == pytest.approx(
        growth, rel=0.02)
    assert 1.8 < growth < 2.0
    with pytest.raises(ValueError, match='fewer than'):
        with_doubled_noise(recording(noise[:WINDOW_FRAMES - 1]))
