"""The bounds' quantile tracker against its equation and its stated guarantee."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.core.body_forecast import BodyForecast
from ngc_ros.core.online_bounds import (
    MIN_RADIUS_M,
    POOLED_BOUND,
    BodyBounds,
    BoundSettings,
    motion_scale,
    offline_radii,
)
from ngc_ros.core.pending_futures import MAX_PENDING

DT_S = 0.04
H, N = 3, 4


def test_a_miss_raises_the_log_radius_by_the_steps_rate_times_coverage_a_hit_lowers_it():
    settings = BoundSettings(coverage=0.8, rate=0.5, pooled_rate=0.0)
    bounds = BodyBounds(np.full((H, N), 0.1), settings)
    future = np.zeros((H, N, 3))
    truth = np.zeros((2, N, 3))
    truth[0, :2, 0] = 0.3            # step 0: joints 0 and 1 lie 0.3 m off (miss), 2, 3 on it
    truth[1, :, 0] = 0.05            # step 2: every joint within 0.1 m (hit)
    miss = bounds.learn(np.array([0, 2]), truth, future[[0, 2]], np.full((2, N), 0.1))
    assert miss.tolist() == [[True, True, False, False], [False] * N]
    expected = np.log(np.full((H, N), 0.1))
    expected[0, :2] += 0.5 * (1 - 0.2)             # step 1 (index 0): the rate itself
    expected[0, 2:] -= 0.5 * 0.2
    expected[2] -= 0.5 / np.sqrt(3) * 0.2          # step 3: rate / sqrt(3)
    np.testing.assert_allclose(np.log(bounds.radii()), expected)


def test_each_scored_step_of_a_tick_counts_even_when_two_predictions_share_it():
    bounds = BodyBounds(np.full((H, N), 0.1),
                        BoundSettings(coverage=0.9, rate=0.4, pooled_rate=0.0))
    truth = np.zeros((2, N, 3))
    truth[0, :, 0] = 0.5                    # the older prediction misses step 1, the newer hits
    bounds.learn(np.array([0, 0]), truth, np.zeros((2, N, 3)), np.full((2, N), 0.1))
    np.testing.assert_allclose(np.log(bounds.radii()[0]),
                               np.log(0.1) + 0.4 * (1 - 0.1) - 0.4 * 0.1)


def test_the_radius_never_falls_below_the_floor():
    bounds = BodyBounds(np.full((H, N), 2 * MIN_RADIUS_M),
                        BoundSettings(0.9, rate=5.0, pooled_rate=0.0))
    for _ in range(10):      # perfect predictions: every step a hit
        bounds.learn(np.arange(H), np.zeros((H, N, 3)), np.zeros((H, N, 3)), bounds.radii())
    np.testing.assert_allclose(bounds.radii(), MIN_RADIUS_M)


def test_the_shared_factor_follows_the_share_of_joints_that_missed():
    """``log g[k] += pooled / sqrt(k) * (mean_j miss - alpha)``, one factor for every joint
    of the step, on top of each joint's own factor."""
    settings = BoundSettings(coverage=0.8, rate=0.5, pooled_rate=0.3)
    bounds = BodyBounds(np.full((H, N), 0.1), settings)
    truth = np.zeros((2, N, 3))
    truth[0, :2, 0] = 0.3            # step 1: half the joints miss
    bounds.learn(np.array([0, 2]), truth, np.zeros((2, N, 3)), np.full((2, N), 0.1))
    expected = np.log(np.full((H, N), 0.1))
    expected[0, :2] += 0.5 * 0.8
    expected[0, 2:] -= 0.5 * 0.2
    expected[0] += 0.3 * (0.5 - 0.2)                # shared: half missed, alpha 0.2
    expected[2] -= (0.5 + 0.3) / np.sqrt(3) * 0.2   # step 3: every joint hit
    np.testing.assert_allclose(np.log(bounds.radii()), expected)


def test_the_shared_factor_stays_within_its_bound():
    """However long every joint misses (or hits), the shared factor alone scales the
    offline radii by at most exp(POOLED_BOUND) either way."""
    initial = np.full((H, N), 0.1)
    bounds = BodyBounds(initial, BoundSettings(0.9, rate=0.0, pooled_rate=2.0))
    for truth_m in (5.0, 0.0):
        for _ in range(50):
            truth = np.zeros((H, N, 3))
            truth[:, :, 0] = truth_m
            bounds.learn(np.arange(H), truth, np.zeros((H, N, 3)), bounds.radii())
        factor = np.exp(POOLED_BOUND if truth_m else -POOLED_BOUND)
        np.testing.assert_allclose(bounds.radii(), initial * factor)


def test_rate_zero_keeps_the_offline_radii():
    initial = np.linspace(0.01, 0.2, H * N).reshape(H, N)
    bounds = BodyBounds(initial, BoundSettings(0.9, rate=0.0, pooled_rate=0.0))
    bounds.learn(np.arange(H), np.ones((H, N, 3)), np.zeros((H, N, 3)), initial)
    np.testing.assert_allclose(bounds.radii(), initial)


def stream_miss_rate(errors_m: np.ndarray, settings: BoundSettings, initial_m: float,
                     rate_hz: float = 30.0) -> tuple[np.ndarray, np.ndarray, int]:
    """A still body whose joint j at tick t is seen ``errors_m[t, j]`` along x off the
    origin, where every prediction puts it; the per-step misses and scored joints, and
    the most predictions in flight at once."""
    forecast = BodyForecast(H, DT_S, None, (np.full((H, N), initial_m), settings))
    stamps = np.rint(1e9 + np.arange(len(errors_m)) * 1e9 / rate_hz).astype(np.int64)
    frames = np.zeros((len(errors_m), N, 3))
    frames[:, :, 0] = errors_m
    missed, scored, in_flight = np.zeros(H), np.zeros(H), 0
    for t in range(12, len(errors_m)):
        out = forecast.update(stamps[t - 12:t + 1], frames[t - 12:t + 1], np.zeros((H, N, 3)),
                              frames[t - 12:t + 1])
        missed += out.bound_missed
        scored += out.bound_scored
        in_flight = max(in_flight, forecast.pending)
    return missed, scored, in_flight


@pytest.mark.parametrize('coverage', [0.5, 0.9])
@pytest.mark.parametrize('pattern', ['exponential', 'adversarial'])
def test_the_long_run_miss_rate_meets_the_stated_bound(coverage, pattern):
    """Whatever the errors (drawn, or a cycle of tiny and large ones that no fixed radius
    covers at the target), the miss rate per step lies within the guarantee's bound of
    1 - coverage: (log(B / b) + G + (d + 1) eta) / (eta T), eta = rate / sqrt(k), with
    the shared factor of the joints moving as well (it may take any value within G)."""
    rng = np.random.default_rng(3)
    ticks = 6000
    if pattern == 'exponential':
        errors = rng.exponential(0.05, size=(ticks, N)) + 0.006
    else:
        cycle = np.array([0.006] * 7 + [0.5] * 3)
        errors = np.tile(cycle, ticks // len(cycle))[:, None] * np.ones((1, N))
    settings = BoundSettings(coverage, rate=0.2, pooled_rate=0.6)
    missed, scored, in_flight = stream_miss_rate(errors, settings, initial_m=0.1)
    low, high = errors.min(), errors.max()
    eta = settings.rate / np.sqrt(np.arange(1, H + 1))
    assert low >= MIN_RADIUS_M * np.exp(POOLED_BOUND + (in_flight + 1) * eta.max())  # idle floor
    bound = (np.log(high / low) + POOLED_BOUND + (in_flight + 1) * eta) / (eta * scored / N)
    miss_rate = missed / scored
    assert (np.abs(miss_rate - (1 - coverage)) <= bound).all(), (miss_rate, bound)
    assert (np.abs(miss_rate - (1 - coverage)) < 0.02).all()     # and it has converged


def test_errors_that_never_miss_cannot_raise_the_miss_rate_and_memory_is_bounded():
    settings = BoundSettings(0.9, rate=0.1)
    forecast = BodyForecast(H, DT_S, None, (np.full((H, N), 0.1), settings))
    frames = np.zeros((2, N, 3))
    for _ in range(MAX_PENDING + 20):     # the same stamp again: nothing ever comes due
        forecast.update(np.array([1, 2]), frames, np.zeros((H, N, 3)), frames)
    assert forecast.pending == MAX_PENDING


def test_offline_radii_are_read_linearly_between_the_calibrated_levels():
    levels = (0.5, 0.9, 0.99)
    radii = np.stack([np.full((H, N), r) for r in (0.01, 0.05, 0.09)])
    np.testing.assert_allclose(offline_radii(levels, radii, 0.9), 0.05)
    np.testing.assert_allclose(offline_radii(levels, radii, 0.7), 0.03)
    np.testing.assert_allclose(offline_radii(levels, radii, 0.99), 0.09)
    assert offline_radii((), (), 0.9) is None
    for coverage in (0.4, 0.995):
        with pytest.raises(ValueError, match='outside the coverage levels'):
            offline_radii(levels, radii, coverage)


@pytest.mark.parametrize('settings', [{'coverage': 1.0}, {'coverage': 0.0},
                                      {'rate': -0.1}, {'rate': float('inf')}])
def test_unusable_settings_are_refused(settings):
    with pytest.raises(ValueError, match='coverage'):
        BoundSettings(**settings)


@pytest.mark.parametrize('spread', [((0.0, 0.1),), ((0.01, -0.1),), ((0.01, float('nan')),),
                                    ((0.01,),)])
def test_an_unusable_spread_is_refused(spread):
    with pytest.raises(ValueError, match='spread'):
        BoundSettings(spread=spread)


def test_the_motion_scale_is_each_steps_line_in_the_joints_last_speed():
    window = np.zeros((4, 3, 3))
    window[-1, 1] = [0.03, 0.04, 0.0]          # joint 1 moved 5 cm in the last 0.05 s
    window[-2, 2] = [0.0, 0.0, 0.01]           # joint 2 came back 1 cm
    window[:-2, 0] = 5.0                       # joint 0 moved before, not in the last step
    spread = ((0.01, 0.02), (0.03, 0.05))
    scale = motion_scale(window, 0.05, 2, spread)
    speeds = np.array([0.0, 1.0, 0.2])         # m/s
    np.testing.assert_allclose(scale, [0.01 + 0.02 * speeds, 0.03 + 0.05 * speeds])
    np.testing.assert_array_equal(motion_scale(window, 0.05, 2, ()), np.ones((2, 3)))


def test_the_published_radius_is_the_multiplier_times_the_scale_and_misses_move_it():
    bounds = BodyBounds(np.full((2, 3), 2.0),
                        BoundSettings(coverage=0.9, rate=0.5, pooled_rate=0.0))
    scale = np.array([[0.01, 0.02, 0.03], [0.1, 0.2, 0.3]])
    radii = bounds.radii(scale)
    np.testing.assert_allclose(radii, 2.0 * scale)
    truth = np.zeros((1, 3, 3))
    future = np.zeros((1, 3, 3))
    future[0, :, 0] = [0.015, 0.05, 0.0]       # joint 0 within 0.02, joint 1 beyond 0.04
    miss = bounds.learn(np.array([0]), truth, future, radii[:1])
    assert miss.tolist() == [[False, True, False]]
    np.testing.assert_allclose(bounds.radii(scale)[0],
                               2.0 * np.exp(0.5 * (np.array([0, 1, 0]) - 0.1)) * scale[0])
