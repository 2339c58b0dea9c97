"""The core publishes each body's filtered label: fresh after any reset of the body, the
same whether ticks are finished one by one or prepared ahead, held through flicker by
the dwell, and counted in the diagnostics.

The model is a small random one saved here, with a sticky CRF chain so that the filter
has a memory to lose; where the test needs the class scores to flicker, the network's
answer for the core's real prepared windows is scripted (:func:`scripted`). Nothing
depends on the embedded default model.
"""
from __future__ import annotations

from itertools import pairwise
from pathlib import Path

import numpy as np
import pytest
import torch
from model_helpers import make_meta, small_config

from ngc_ros.core.predictor_core import CoreConfig, Frame, Prediction, PredictorCore, StepPlan
from ngc_ros.data.taxonomy import UNKNOWN
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import Inference, ModelRunner
from ngc_ros.pipeline.diagnostics import (
    DiagnosticsReporter,
    LatencyWindow,
    PipelineCounters,
    PipelineState,
)

MS = 1_000_000
PERIOD_NS = 33 * MS
POWER = 0.5


def skeleton(t: float) -> np.ndarray:
    """A 5-joint body (root, two hips, two moving joints) that keeps moving."""
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.1, 1.0], [0.0, -0.1, 1.0],
                     [0.3 * np.sin(3 * t), 0.0, 1.5], [0.2 * np.cos(2 * t), 0.2, 0.5]])


def checkpoint(tmp_path: Path) -> Path:
    torch.manual_seed(1)
    config = small_config()
    model = NGCNet(config).eval()
    with torch.no_grad():
        model.action_decoder.crf.transitions.copy_(3.0 * torch.eye(config.num_classes))
    return save_checkpoint(tmp_path / 'sticky.pt', model, make_meta(config))


def core_of(path, **config) -> PredictorCore:
    return PredictorCore(ModelRunner.from_checkpoint(path),
                         CoreConfig(max_gap_s=0.2, label_evidence_power=POWER, **config))


#: (body id, stamp, frame id) of each pushed frame.
Push = tuple[int, int, str]
FIRST = [5_000 * MS + k * PERIOD_NS for k in range(20)]


def stream(reset: str = 'gap') -> list[Push]:
    """Body 0 at 30 Hz: 20 frames, then ``reset``, then 20 more frames of body 0."""
    then = FIRST[-1] + PERIOD_NS
    second = {'gap': [(0, then + 300 * MS + k * PERIOD_NS, 'cam') for k in range(20)],
              'stamp_backwards': [(0, FIRST[0] - 2_000 * MS + k * PERIOD_NS, 'cam')
                                  for k in range(20)],
              'frame_id_changed': [(0, then + k * PERIOD_NS, 'cam2') for k in range(20)],
              'evicted': [(1, then, 'cam')] + [(0, then + k * PERIOD_NS, 'cam')
                                                for k in range(1, 21)]}[reset]
    return [(0, stamp, 'cam') for stamp in FIRST] + second


def frame(stamp: int, frame_id: str = 'cam') -> Frame:
    return Frame(stamp, skeleton(stamp * 1e-9), frame_id)


def fresh_belief(scores: np.ndarray) -> np.ndarray:
    """The belief of a fresh filter: uniform prior times the first evidence, untempered."""
    return scores / scores.sum()


@pytest.fixture
def sticky(tmp_path):
    return checkpoint(tmp_path)


def scripted(core: PredictorCore, plan: StepPlan) -> Inference | None:
    """The network's answer for a plan, with flickering class scores drawn from each
    window's stamp (the same stamp always gets the same scores)."""
    if not plan.todo:
        return None
    c, classes = core.runner.meta.config, len(core.runner.meta.class_names)
    scores = []
    for pending in plan.todo:
        rng = np.random.default_rng(pending.stamp_ns)
        favourite = (pending.stamp_ns // (200 * MS)) % classes if rng.random() < 0.7 \
            else rng.integers(classes)
        scores.append(0.4 * rng.dirichlet(np.ones(classes)) + 0.6 * np.eye(classes)[favourite])
    rows = len(plan.todo)
    return Inference(np.zeros((rows, c.horizon, c.num_joints, 3)),
                     np.zeros((rows, c.tau), np.int64), np.array(scores))


def one_by_one(core: PredictorCore, pushes: list[Push]) -> list[Prediction | None]:
    """Each frame pushed, body 0's step prepared and finished before the next push (the
    node's order)."""
    out = []
    for body_id, stamp, frame_id in pushes:
        core.push(body_id, frame(stamp, frame_id))
        plan = core.prepare([0])
        out.append(core.finish(plan, scripted(core, plan))[0])
    return out


@pytest.mark.parametrize('reset', ['gap', 'stamp_backwards', 'frame_id_changed', 'evicted'])
def test_a_body_reset_starts_its_label_filter_afresh(sticky, reset):
    core = core_of(sticky, label_dwell_s=0.0, max_bodies=1)
    made = [p for p in one_by_one(core, stream(reset)) if p is not None]
    if reset == 'evicted':  # body 1 evicted body 0, which then evicted body 1
        assert core.stats.evicted_bodies == 2 and not core.stats.resets
    else:
        assert core.stats.resets == {reset: 1}
    after_reset = len(made) - next(k for k, p in enumerate(reversed(made))
                                   if p.stamp_ns in FIRST)
    for k, p in enumerate(made):
        fresh = fresh_belief(p.scores)
        if k in (0, after_reset):
            np.testing.assert_allclose(p.filtered_scores, fresh, rtol=1e-12)
            assert p.label == p.class_names[int(np.argmax(fresh))]
        else:  # carried through the chain: not the tick's evidence alone
            assert not np.allclose(p.filtered_scores, fresh, rtol=1e-6)
        assert p.filtered_scores.sum() == pytest.approx(1.0)


def test_steps_prepared_ahead_of_a_reset_finish_with_the_labels_of_one_by_one_ticks(sticky):
    """As offline replay batches: every push (the reset too) before any step finishes."""
    want = one_by_one(exact := core_of(sticky, label_dwell_s=0.05), stream())
    ahead = core_of(sticky, label_dwell_s=0.05)
    plans = []
    for body_id, stamp, frame_id in stream():
        ahead.push(body_id, frame(stamp, frame_id))
        plans.append(ahead.prepare([0]))
    got = [ahead.finish(plan, scripted(ahead, plan))[0] for plan in plans]
    assert [p is None for p in got] == [p is None for p in want]
    pairs = [(g, w) for g, w in zip(got, want, strict=True) if w is not None]
    assert len(pairs) > 20 and exact.stats.label_changes >= 2
    for g, w in pairs:
        assert (g.stamp_ns, g.label) == (w.stamp_ns, w.label)
        np.testing.assert_array_equal(g.filtered_scores, w.filtered_scores)
    assert (ahead.stats.label_changes, ahead.stats.unknown_labels) == (
        exact.stats.label_changes, exact.stats.unknown_labels)


def test_the_dwell_holds_the_label_through_the_flicker(sticky):
    """Changes are counted within each filling of the buffer (a reset starts afresh)."""
    counts = {}
    for dwell_s in (0.0, 100.0):
        core = core_of(sticky, label_dwell_s=dwell_s)
        made = [p for p in one_by_one(core, stream()) if p is not None]
        fillings = ([p.label for p in made if p.stamp_ns in FIRST],
                    [p.label for p in made if p.stamp_ns not in FIRST])
        changes = sum(a != b for labels in fillings for a, b in pairwise(labels))
        assert core.stats.label_changes == changes
        counts[dwell_s] = changes
    assert counts[0.0] > 2 and counts[100.0] == 0


def test_an_old_checkpoint_publishes_its_own_class_names(sticky):
    """No taxonomy, unknown_below 0: the filtered label is one of the class names."""
    core = core_of(sticky)
    assert core.runner.meta.taxonomy == {} and core.runner.meta.unknown_below == 0.0
    for stamp in FIRST:
        core.push(0, frame(stamp))
        prediction = core.step(0)
        if prediction is not None:
            assert prediction.label in prediction.class_names


def test_the_checkpoints_young_floors_judge_a_bodys_first_ticks_unless_a_floor_is_set(
        tmp_path):
    """A floor no label reaches (0.999) after a first-tick floor of 0: the first tick is
    labelled, the rest unknown; a floor set on the node applies from the first tick."""
    torch.manual_seed(1)
    config = small_config()
    model = NGCNet(config).eval()
    path = save_checkpoint(tmp_path / 'young.pt', model,
                           make_meta(config, unknown_below=0.999, unknown_below_first=(0.0,)))
    pushes = [(0, stamp, 'cam') for stamp in FIRST]         # one filling, no reset
    labels = [p.label for p in one_by_one(core_of(path, label_dwell_s=0.0), pushes)
              if p is not None]
    assert len(labels) > 5 and labels[0] != UNKNOWN and set(labels[1:]) == {UNKNOWN}
    fixed = [p.label for p in one_by_one(core_of(path, label_dwell_s=0.0,
                                                 label_unknown_below=0.999), pushes)
             if p is not None]
    assert set(fixed) == {UNKNOWN}


def test_diagnostics_report_the_label_changes_and_unknown_labels(sticky):
    core = core_of(sticky, label_dwell_s=0.0, label_unknown_below=0.7)
    one_by_one(core, stream())
    assert core.stats.label_changes > 0 and core.stats.unknown_labels > 0
    status = DiagnosticsReporter('predictor', 'input', 0.0).report(
        1.0, 40, PipelineState.of(core, PipelineCounters()), LatencyWindow())
    values = {kv.key: kv.value for kv in status.values}
    assert (values['label_changes'], values['unknown_labels']) == (
        str(core.stats.label_changes), str(core.stats.unknown_labels))


def test_label_settings_retuned_while_running_apply_to_the_running_filter(sticky):
    """A runtime set of the label parameters (the node's ``label_*``): the body's filter
    goes on under the new settings, keeping its belief (no reset, no fresh filter)."""
    core, same = core_of(sticky, label_dwell_s=0.0), core_of(sticky, label_dwell_s=0.0)
    half = len(FIRST) // 2
    before = one_by_one(core, stream()[:half])
    one_by_one(same, stream()[:half])
    assert core.stats.unknown_labels == 0 and before[-1] is not None
    core.retune_labels(dwell_s=0.0, evidence_power=POWER, unknown_below=0.999)
    after = one_by_one(core, stream()[half:len(FIRST)])
    untouched = one_by_one(same, stream()[half:len(FIRST)])
    assert all(p.label == 'unknown' for p in after)
    assert core.stats.unknown_labels == len(after) and core.stats.resets == same.stats.resets
    for retuned, kept in zip(after, untouched, strict=True):   # the same belief, carried on
        np.testing.assert_allclose(retuned.filtered_scores, kept.filtered_scores)
    with pytest.raises(ValueError, match='evidence_power'):
        core.retune_labels(dwell_s=0.0, evidence_power=0.0, unknown_below=None)
    assert core.config.label_unknown_below == 0.999   # a refused retune changed nothing


def test_the_core_refuses_an_unknown_label_set(sticky):
    with pytest.raises(ValueError, match='coarse'):
        core_of(sticky, label_set='coarse')
