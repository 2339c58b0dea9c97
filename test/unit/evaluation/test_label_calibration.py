"""The unknown floor: the miss-rate quantile of the confidence of right held-out labels."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.cmu_clips import default_cmu_dir, load_clip
from ngc_ros.evaluation import held_out_streams, label_calibration
from ngc_ros.evaluation.held_out_streams import stream_held_out
from ngc_ros.evaluation.label_calibration import (
    calibrate_unknown,
    held_ticks,
    young_floors,
    young_ticks,
)
from ngc_ros.model.runner import ModelRunner

CLIP = default_cmu_dir() / '131_01.bvh'
needs_clip = pytest.mark.skipif(not CLIP.is_file(), reason='CMU clip 131_01.bvh not present')


@needs_clip
@pytest.mark.parametrize('miss_rate', [0.0, 0.1, 0.5])
def test_the_floor_keeps_all_but_the_miss_rate_of_right_labels(ntu_model, monkeypatch,
                                                               miss_rate):
    monkeypatch.setattr(held_out_streams, 'SECONDS_PER_CLIP', 3.0)
    runner = ModelRunner.from_checkpoint(ntu_model)
    motion = load_clip(CLIP, target_layout='ntu-25')
    # One clip per class: whatever the random model says, some ticks are right.
    clips = [LabelledClip(motion.positions, np.full(len(motion.positions), k), motion.fps,
                          f'label {k}') for k in range(len(runner.meta.class_names))]
    streams = stream_held_out(runner, clips)
    result = calibrate_unknown(runner, streams, miss_rate=miss_rate)
    ticks = [held_ticks(runner, stream) for stream in streams]
    confidence = np.concatenate([c for c, _ in ticks])
    right = np.concatenate([r for _, r in ticks])
    assert result.ticks == len(right) and result.accuracy == pytest.approx(right.mean())
    below = (confidence[right] < result.unknown_below).mean()
    assert below <= miss_rate + 1e-9
    if miss_rate == 0.0:
        assert result.unknown_below == pytest.approx(confidence[right].min())
    assert 0.0 <= result.unknown_below <= label_calibration.MAX_FLOOR
    assert result.unknown_share == pytest.approx((confidence < result.unknown_below).mean())


@needs_clip
def test_no_right_label_is_refused(ntu_model, monkeypatch):
    monkeypatch.setattr(held_out_streams, 'SECONDS_PER_CLIP', 1.0)
    runner = ModelRunner.from_checkpoint(ntu_model)
    motion = load_clip(CLIP, target_layout='ntu-25')
    nowhere = LabelledClip(motion.positions, np.full(len(motion.positions), -1), motion.fps)
    with pytest.raises(ValueError, match='no held-out tick'):
        calibrate_unknown(runner, stream_held_out(runner, [nowhere]))


def test_young_floors_are_each_ticks_quantile_never_falling_and_stop_at_the_floor():
    rng = np.random.default_rng(5)
    levels = np.array([0.3, 0.5, 0.45, 0.7, 0.9, 0.6])     # per tick: where right ones sit
    confidence = levels[None, :] + rng.uniform(0.0, 0.05, (400, 6))
    right = np.ones((400, 6), dtype=bool)
    right[:200, 1] = False                                   # wrong ones do not count
    confidence[:200, 1] = 0.0
    floors = young_floors(confidence, right, floor=0.8, miss_rate=0.0)
    expected = [confidence[:, 0].min(), confidence[200:, 1].min()]
    expected += [expected[-1]]                               # tick 3 lower: kept at tick 2's
    expected += [confidence[:, 3].min()]                     # tick 5 reaches 0.8: stop
    assert floors == pytest.approx(tuple(expected))


@needs_clip
def test_a_young_run_from_a_streams_first_tick_is_the_cores_own_filter(ntu_model,
                                                                       monkeypatch):
    monkeypatch.setattr(held_out_streams, 'SECONDS_PER_CLIP', 3.0)
    runner = ModelRunner.from_checkpoint(ntu_model)
    motion = load_clip(CLIP, target_layout='ntu-25')
    clips = [LabelledClip(motion.positions, np.zeros(len(motion.positions), dtype=int),
                          motion.fps, 'a')]
    streams = stream_held_out(runner, clips)
    confidence, right = young_ticks(runner, streams, 6)
    core_confidence, core_right = held_ticks(runner, streams[0])
    np.testing.assert_allclose(confidence[0], core_confidence[:6], rtol=1e-12)
    assert right[0].tolist() == core_right[:6].tolist()
    starts = range(0, len(streams[0].predictions) - 6 + 1, label_calibration.START_STRIDE)
    assert confidence.shape == (len(starts), 6)
