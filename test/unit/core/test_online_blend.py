"""The online factor on the network's predicted motion, against its equations."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest

from ngc_ros.core.body_forecast import BodyForecast
from ngc_ros.core.online_blend import BlendSettings
from ngc_ros.core.pending_futures import MAX_PENDING, PendingFutures

DT_NS = 40_000_000
TAU, H, N = 10, 3, 2


def grid(end_ns: int) -> np.ndarray:
    return end_ns - DT_NS * np.arange(TAU - 1, -1, -1)


def blend_of(settings: BlendSettings) -> BodyForecast:
    """A body's forecast state with the blend alone (no bounds)."""
    return BodyForecast(H, 0.04, settings, None)


class Tag(NamedTuple):
    """A record of one field: the prediction's name."""

    name: np.ndarray


def tag(name: str) -> Tag:
    return Tag(np.array(name))


def names(reached) -> list[str]:
    """The record of each reached step's prediction, read as the core reads them."""
    return [] if reached.kept is None else reached.kept.name[reached.rows].tolist()


def test_each_predicted_instant_is_scored_once_read_linearly_between_frames():
    pending = PendingFutures(H, 0.04)
    pending.add(10 * DT_NS, tag('first'))
    frames = np.arange(TAU, dtype=float)[:, None, None] * np.ones((TAU, N, 3))
    # Frames a quarter period later than the grid: step 1 (t + dt) lies 3/4 of the way
    # from the second newest frame to the newest; steps 2 and 3 are not reached yet.
    reached = pending.score(grid(11 * DT_NS) + DT_NS // 4, frames)
    assert names(reached) == ['first'] and reached.steps.tolist() == [0]
    np.testing.assert_allclose(reached.truth, np.full((1, N, 3), TAU - 2 + 0.75))
    again = pending.score(grid(11 * DT_NS) + DT_NS // 4, frames)      # scored already
    assert names(again) == [] and again.steps.size == 0 and again.truth.shape == (0, N, 3)
    reached = pending.score(grid(13 * DT_NS), frames)
    assert reached.steps.tolist() == [1, 2] and len(pending) == 0      # done: dropped


def test_nothing_is_reached_before_anything_was_kept():
    reached = PendingFutures(H, 0.04).score(grid(10 * DT_NS), np.zeros((TAU, N, 3)))
    assert reached.kept is None and reached.rows.size == reached.steps.size == 0
    assert reached.truth.shape == (0, N, 3)


def test_predictions_are_scored_oldest_first_and_dropped_only_when_done():
    """Three predictions 1 dt apart; a tick 2 dt after the newest reaches steps 1-3 of the
    oldest, 1-2 of the middle one, 1 of the newest: in that order, each with its record."""
    pending = PendingFutures(H, 0.04)
    for k, name in enumerate('abc'):
        pending.add((10 + k) * DT_NS, tag(name))
    frames = np.arange(TAU, dtype=float)[:, None, None] * np.ones((TAU, N, 3))
    reached = pending.score(grid(13 * DT_NS), frames)
    assert names(reached) == ['a', 'a', 'a', 'b', 'b', 'c']
    assert reached.steps.tolist() == [0, 1, 2, 0, 1, 0]
    # frame j of the window holds the value j at stamp (4 + j) dt: instant t + (k + 1) dt
    stamps = np.array([11, 12, 13, 12, 13, 13])
    np.testing.assert_allclose(reached.truth[:, 0, 0], stamps - 4)
    assert len(pending) == 2                       # 'a' is done, 'b' and 'c' wait
    reached = pending.score(grid(15 * DT_NS), frames)
    assert names(reached) == ['b', 'c', 'c'] and reached.steps.tolist() == [2, 1, 2]
    assert len(pending) == 0


def test_records_stay_with_their_predictions_across_many_adds_and_drops():
    """A prediction every dt for 200 ticks, scored as it goes: the record read at each
    reached step is always that step's own prediction's (its stamp), whatever the rows'
    storage moved meanwhile."""
    pending = PendingFutures(H, 0.04)
    frames = np.zeros((TAU, N, 3))
    for k in range(200):
        reached = pending.score(grid((10 + k) * DT_NS), frames)
        made_ns = reached.kept.name[reached.rows] if reached.kept is not None else []
        expected = (10 + k) * DT_NS - (reached.steps + 1) * DT_NS
        assert np.array_equal(np.asarray(made_ns, dtype=np.int64), expected)
        pending.add((10 + k) * DT_NS, Tag(np.array((10 + k) * DT_NS)))
        assert len(pending) <= H


def test_an_instant_lost_in_a_gap_is_never_scored():
    pending = PendingFutures(H, 0.04)
    pending.add(10 * DT_NS, tag('lost'))
    assert names(pending.score(grid(30 * DT_NS), np.zeros((TAU, N, 3)))) == []
    assert len(pending) == 0


def test_before_evidence_the_network_has_the_prior_factor_and_the_blend_is_convex():
    blend = blend_of(BlendSettings(prior=0.7))
    window = np.zeros((TAU, N, 3))
    network = np.ones((H, N, 3))
    out, weight = blend.update(grid(10 * DT_NS), window, network, window)[:2]
    np.testing.assert_allclose(weight, 0.7)
    np.testing.assert_allclose(out, 0.7 * network)      # held (zero) + 0.7 (network - held)


def test_a_scored_step_gives_the_prior_weighted_least_squares_factor():
    """Step 1 of a prediction made at t is scored at the first tick whose window holds
    t + dt: A = <d, t>, B = |d|^2, S = |d|^2, a = (A + m p S) / (B + m S) with the joint's
    prior p pulled halfway toward the step's factor over all joints."""
    settings = BlendSettings(half_life_s=1e9, prior=0.9, prior_windows=2.0, pool=0.5)
    blend = blend_of(settings)
    still = np.zeros((TAU, N, 3))
    network = np.zeros((H, N, 3))
    network[:, 0, 0] = 0.3                 # joint 0: the network says x = 0.3 m
    network[:, 1, 1] = 0.2                 # joint 1: y = 0.2 m
    blend.update(grid(10 * DT_NS), still, network, still)
    seen = still.copy()
    seen[-1, 0, 0] = 0.1                   # joint 0 went a third of the way
    seen[-1, 1, 1] = -0.1                  # joint 1 the other way
    weight = blend.update(grid(11 * DT_NS), seen, network, seen).blend_weights
    agreement = np.array([0.3 * 0.1, 0.2 * -0.1])
    spread = np.array([0.3 ** 2, 0.2 ** 2])
    mass = 2.0 * spread
    step = (agreement.sum() + 0.9 * mass.sum()) / (spread.sum() + mass.sum())
    prior = 0.5 * step + 0.5 * 0.9
    np.testing.assert_allclose(weight[0], (agreement + prior * mass) / (spread + mass))
    np.testing.assert_allclose(weight[1:], 0.9)                       # not due yet


def test_the_factor_is_clipped_to_between_standing_still_and_the_network():
    blend = blend_of(BlendSettings(half_life_s=1e9, prior=0.5, prior_windows=1e-6))
    window = np.zeros((TAU, N, 3))
    network = np.full((H, N, 3), 0.1)
    blend.update(grid(10 * DT_NS), window, network, window)
    seen = window.copy()
    seen[-1, 0] = -0.1                     # joint 0 went the other way: a < 0, clipped
    seen[-1, 1] = 0.3                      # joint 1 three times as far: a > 1, clipped
    weight = blend.update(grid(11 * DT_NS), seen, network, seen).blend_weights
    np.testing.assert_allclose(weight[0], [0.0, 1.0], atol=1e-5)


def test_the_sums_fade_with_the_half_life_and_a_gap_scores_nothing():
    blend = blend_of(BlendSettings(half_life_s=1.0, prior=0.9, prior_windows=1.0, pool=0.0))
    window = np.zeros((TAU, N, 3))
    network = np.full((H, N, 3), 0.2)
    blend.update(grid(10 * DT_NS), window, network, window)
    blend.update(grid(11 * DT_NS), window, network, window)    # step 1: the body stayed
    # a = (0 + 0.9 S) / (B + S) with B = S: 0.45 at step 1. One half-life later every
    # pending instant lies before the window (a gap): B halves, S stays: 0.9 / 1.5.
    later = blend.update(grid(11 * DT_NS + 1_000_000_000), window,
                         network, window).blend_weights
    np.testing.assert_allclose(later[0], 0.9 / 1.5)
    np.testing.assert_allclose(later[1:], 0.9)


def test_it_goes_to_standing_still_then_to_the_network_and_between_when_it_overshoots():
    rng = np.random.default_rng(0)
    blend = blend_of(BlendSettings(half_life_s=1.0))
    end = 10 * DT_NS
    for tick in range(100):    # a still person with noise: the network drifts, standing wins
        window = rng.normal(0.0, 0.002, (TAU, N, 3))
        weight = blend.update(grid(end + tick * DT_NS), window,
                              np.full((H, N, 3), 0.05), window).blend_weights
    assert (weight < 0.05).all()
    position = 0.0
    for tick in range(100, 300):   # now walking at 1 m/s along x: the network is exact
        position += 0.04
        window = np.zeros((TAU, N, 3))
        window[:, :, 0] = position - 0.04 * np.arange(TAU - 1, -1, -1)[:, None]
        network = np.zeros((H, N, 3))
        network[:, :, 0] = position + 0.04 * np.arange(1, H + 1)[:, None]
        out = blend.update(grid(end + tick * DT_NS), window, network, window)
    assert (out.blend_weights > 0.95).all()
    errors = {'blend': [], 'network': [], 'still': []}
    for tick in range(300, 500):   # the network predicts twice the motion: a -> 1/2
        position += 0.04
        window = np.zeros((TAU, N, 3))
        window[:, :, 0] = position - 0.04 * np.arange(TAU - 1, -1, -1)[:, None]
        network = np.zeros((H, N, 3))
        network[:, :, 0] = position + 0.08 * np.arange(1, H + 1)[:, None]
        out = blend.update(grid(end + tick * DT_NS), window, network, window)
        truth = position + 0.04 * np.arange(1, H + 1)[:, None]
        if tick >= 400:
            for name, guess in (('blend', out.future), ('network', network),
                                ('still', window[-1:])):
                errors[name].append(np.abs(guess[..., 0] - truth).mean())
    np.testing.assert_allclose(out.blend_weights, 0.5, atol=0.02)
    assert np.mean(errors['blend']) < 0.1 * min(np.mean(errors['network']),
                                                np.mean(errors['still']))


def test_each_joint_has_its_own_factor():
    """Joint 0: the network is exact; joint 1 (a lost leg): it drifts where the joint stays."""
    blend = blend_of(BlendSettings(half_life_s=1.0))
    end, position = 10 * DT_NS, 0.0
    for tick in range(150):
        position += 0.04
        window = np.zeros((TAU, N, 3))
        window[:, 0, 0] = position - 0.04 * np.arange(TAU - 1, -1, -1)   # joint 0 walks
        network = np.zeros((H, N, 3))
        network[:, 0, 0] = position + 0.04 * np.arange(1, H + 1)
        network[:, 1, 1] = 0.1                                          # joint 1 held still
        out = blend.update(grid(end + tick * DT_NS), window, network, window)
    weight = out.blend_weights
    assert weight.shape == (H, N)
    # the drifting joint's prior is pulled toward its body's (pool): a few % remain
    assert (weight[:, 0] > 0.95).all() and (weight[:, 1] < 0.1).all()
    np.testing.assert_allclose(out.future[:, 1], (weight[:, 1:] * network[:, 1]), atol=1e-12)


def test_one_call_for_a_tick_equals_one_call_per_scored_step_in_order():
    """After lost frames two predictions reach the same step at one tick: the batched
    update gives the sums of one update per scored step, oldest first (not order-free:
    the loss scale is a running mean)."""
    from ngc_ros.core.online_blend import BodyBlend
    rng = np.random.default_rng(3)
    steps = np.array([0, 1, 0, 2, 0])
    truth, network, held = (rng.normal(size=(len(steps), N, 3)) for _ in range(3))
    batched, single = BodyBlend(H), BodyBlend(H)
    batched.learn(steps, truth, network, held)
    for i in range(len(steps)):
        single.learn(steps[i:i + 1], truth[i:i + 1], network[i:i + 1], held[i:i + 1])
    np.testing.assert_array_equal(batched.weights(), single.weights())
    reordered = BodyBlend(H)
    order = [2, 1, 0, 3, 4]
    reordered.learn(steps[order], truth[order], network[order], held[order])
    assert not np.array_equal(reordered.weights(), single.weights())

def test_memory_is_bounded_and_settings_are_checked():
    blend = blend_of(BlendSettings(prior=0.0))
    window = np.zeros((TAU, N, 3))
    for _ in range(MAX_PENDING + 50):       # the same stamp: nothing ever comes due
        blend.update(grid(10 * DT_NS), window, np.ones((H, N, 3)), window)
    assert blend.pending == MAX_PENDING
    blend.update(grid(11 * DT_NS), window, np.ones((H, N, 3)), window)
    assert (blend.blend.weights()[0] < 0.5).all()
    for settings in ({'half_life_s': 0.0}, {'prior': 1.5}, {'prior': float('nan')},
                     {'prior_windows': 0.0}, {'pool': -0.1}):
        with pytest.raises(ValueError, match='half-life'):
            BlendSettings(**settings)
