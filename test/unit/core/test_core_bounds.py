"""The core publishes each body's bounds: the checkpoint's radii to start, kept by the
quantile tracker on the body's own later frames, afresh after a reset, the same whether
ticks finish one by one or prepared ahead, counted for the diagnostics.

The model is a small random one saved here with made-up calibrated radii
(:func:`model_helpers.bound_table`); nothing depends on the embedded default model.
"""
from __future__ import annotations

import numpy as np
import pytest
import torch
from model_helpers import BOUND_LEVELS, bound_table, make_meta, small_config

from ngc_ros.core.online_bounds import offline_radii
from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore, infer_plans
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner
from ngc_ros.pipeline.diagnostics import (
    DiagnosticsReporter,
    LatencyWindow,
    PipelineCounters,
    PipelineState,
)
from ngc_ros.pipeline.tick import PredictionPipeline

MS = 1_000_000
PERIOD_NS = 33 * MS
START_NS = 5_000 * MS


def skeleton(t: float) -> np.ndarray:
    """A 5-joint body (root, two hips, two moving joints) that keeps moving."""
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.1, 1.0], [0.0, -0.1, 1.0],
                     [0.3 * np.sin(3 * t), 0.0, 1.5], [0.2 * np.cos(2 * t), 0.2, 0.5]])


@pytest.fixture
def bounded(tmp_path):
    torch.manual_seed(1)
    config = small_config()
    meta = make_meta(config, bound_levels=BOUND_LEVELS, bound_radii=bound_table(config))
    return save_checkpoint(tmp_path / 'bounded.pt', NGCNet(config).eval(), meta)


def core_of(path, **config) -> PredictorCore:
    return PredictorCore(ModelRunner.from_checkpoint(path), CoreConfig(max_gap_s=0.2, **config))


def stamps(count: int, start: int = START_NS) -> list[int]:
    return [start + k * PERIOD_NS for k in range(count)]


def one_by_one(core: PredictorCore, pushes: list[int]) -> list:
    """Each frame pushed and body 0 stepped before the next (the node's order)."""
    out = []
    for stamp in pushes:
        core.push(0, Frame(stamp, skeleton(stamp * 1e-9), 'cam'))
        out.append(core.step(0))
    return [p for p in out if p is not None]


def test_the_first_bounds_are_the_checkpoints_then_the_tracker_moves_them(bounded):
    core = core_of(bounded, bound_coverage=0.7)
    start = offline_radii(BOUND_LEVELS, bound_table(small_config()), 0.7)
    made = one_by_one(core, stamps(60))
    np.testing.assert_allclose(made[0].bounds, start, rtol=1e-12)   # exp(log(r))
    assert not np.allclose(made[-1].bounds, start)
    scored, missed = core.stats.bound_scored, core.stats.bound_missed
    assert sorted(scored) == list(range(core.horizon))
    assert all(0 <= missed[k] <= scored[k] for k in scored)


def test_rates_zero_publish_the_checkpoints_radii_on_every_tick(bounded):
    core = core_of(bounded, bound_adaptation_rate=0.0, bound_pooled_rate=0.0)
    for prediction in one_by_one(core, stamps(40)):
        np.testing.assert_allclose(prediction.bounds, core.offline_bounds, rtol=1e-12)


def test_a_checkpoint_with_a_spread_scales_its_multipliers_by_each_ticks_motion(tmp_path):
    torch.manual_seed(1)
    config = small_config()
    spread = tuple((0.01 * (k + 1), 0.05 * (k + 1)) for k in range(config.horizon))
    meta = make_meta(config, bound_levels=BOUND_LEVELS, bound_radii=bound_table(config),
                     bound_spread=spread)
    path = save_checkpoint(tmp_path / 'spread.pt', NGCNet(config).eval(), meta)
    core = core_of(path, bound_adaptation_rate=0.0, bound_pooled_rate=0.0)
    made = one_by_one(core, stamps(40))
    for prediction in made:
        speeds = np.linalg.norm(prediction.observed[-1] - prediction.observed[-2],
                                axis=-1) / prediction.dt_s
        scale = np.array([a + b * speeds for a, b in spread])
        np.testing.assert_allclose(prediction.bounds, core.offline_bounds * scale,
                                   rtol=1e-12)
    moving = made[-1].bounds[:, 3] / core.offline_bounds[:, 3]
    still = made[-1].bounds[:, 0] / core.offline_bounds[:, 0]   # the root does not move
    assert (moving > still).all()


def test_a_reset_of_the_body_starts_its_bounds_afresh(bounded):
    core = core_of(bounded)
    first = one_by_one(core, stamps(40))
    after_gap = one_by_one(core, stamps(40, first[-1].stamp_ns + 500 * MS))
    assert core.stats.resets == {'gap': 1}
    assert not np.allclose(first[-1].bounds, core.offline_bounds)
    np.testing.assert_allclose(after_gap[0].bounds, core.offline_bounds, rtol=1e-12)


def test_steps_prepared_ahead_finish_with_the_bounds_of_one_by_one_ticks(bounded):
    """As offline replay batches (one network call per plan, so the same bits)."""
    pushes = stamps(30) + stamps(30, START_NS + 30 * PERIOD_NS + 400 * MS)
    exact = core_of(bounded)
    want = one_by_one(exact, pushes)
    ahead = core_of(bounded)
    plans = []
    for stamp in pushes:
        ahead.push(0, Frame(stamp, skeleton(stamp * 1e-9), 'cam'))
        plans.append(ahead.prepare([0]))
    outs = infer_plans(ahead.runner, plans, batch_size=1)
    got = [p for plan, out in zip(plans, outs, strict=True)
           for p in ahead.finish(plan, out) if p is not None]
    assert len(got) == len(want) > 30
    for g, w in zip(got, want, strict=True):
        assert g.stamp_ns == w.stamp_ns
        np.testing.assert_array_equal(g.bounds, w.bounds)
    assert ahead.stats.bound_missed == exact.stats.bound_missed
    assert ahead.stats.bound_scored == exact.stats.bound_scored


def test_a_coverage_outside_the_calibrated_levels_is_refused(bounded):
    with pytest.raises(ValueError, match='outside the coverage levels'):
        core_of(bounded, bound_coverage=0.995)


def test_without_calibrated_bounds_none_are_published_and_it_is_said_once(tiny_checkpoint):
    core = core_of(tiny_checkpoint)
    warnings = []
    pipeline = PredictionPipeline(core, lambda key, text: warnings.append(key), clock=None)
    assert warnings == ['bounds_uncalibrated']
    assert all(p.bounds is None for p in one_by_one(core, stamps(30)))
    state = pipeline.state()
    status = DiagnosticsReporter('n', 'h', 0.0).report(1.0, 30, state, LatencyWindow())
    values = {kv.key: kv.value for kv in status.values}
    assert values['bound_coverage_target'] == 'n/a' and values['bound_coverage_40ms'] == 'n/a'


def test_diagnostics_report_the_running_coverage_per_horizon(bounded):
    core = core_of(bounded)
    reporter = DiagnosticsReporter('n', 'h', 0.0)
    before = reporter.report(0.5, 0, PipelineState.of(core, PipelineCounters()),
                             LatencyWindow())
    assert {kv.key: kv.value for kv in before.values}['bound_coverage_160ms'] == 'n/a'
    one_by_one(core, stamps(60))
    status = reporter.report(1.0, 60, PipelineState.of(core, PipelineCounters()),
                             LatencyWindow())
    values = {kv.key: kv.value for kv in status.values}
    assert values['bound_coverage_target'] == '0.9'
    for k, ms in enumerate((40, 80, 120, 160)):
        expected = 1 - core.stats.bound_missed[k] / core.stats.bound_scored[k]
        assert values[f'bound_coverage_{ms}ms'] == f'{expected:.3f}'
