"""A checkpoint scored by ``evaluate`` and run by the node gives the same predictions.

``evaluate`` scores position models on body-frame windows cut from whole clips
(:func:`~ngc_ros.data.tracker_views.windows_of`, batched through ``runner.predict``);
the node streams frames into the inference core, which keeps per-body buffers, resamples
them to the model's period, moves each window into the body frame, runs the network one
tick at a time and returns the future in the input frame. On a clip recorded at the
model's own rate (no resampling on either side) both must give the same future, within
float32 rounding, for every window: the embedded default model, a synthetic walker.
"""
from __future__ import annotations

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, Frame, PredictorCore
from ngc_ros.data.body_frame import body_frame
from ngc_ros.data.clip_windows import LabelledClip, heading_joints
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.synthetic import generate_sequence
from ngc_ros.data.tracker_views import LAYOUT, windows_of
from ngc_ros.model.runner import ModelRunner

START_NS = 1_000_000_000


def test_evaluate_windows_and_node_ticks_predict_the_same_future():
    runner = ModelRunner.from_checkpoint(None)
    meta = runner.meta
    fps = 1.0 / meta.frame_period_s
    motion = generate_sequence(7, [('walk', 3.0), ('wave', 2.0)], fps=fps, layout=LAYOUT)
    clip = LabelledClip(motion.positions, np.zeros(len(motion.positions), int), fps, 'walker')
    windows = windows_of([clip], meta.tau, meta.horizon, meta.frame_period_s, stride=1)
    evaluated = np.asarray(runner.predict(windows.observed))          # body frame
    core = PredictorCore(runner, CoreConfig(online_blend=False))
    period_ns = int(round(meta.frame_period_s * 1e9))
    ticked = []
    for k, joints in enumerate(motion.positions):
        core.push(0, Frame(START_NS + k * period_ns, joints, 'sensor'))
        prediction = core.step(0)
        if prediction is not None:
            frame = body_frame(prediction.observed, heading_joints(get_layout(LAYOUT)))
            ticked.append((frame.to_body(prediction.observed), frame.to_body(prediction.future)))
    # Window i of evaluate ends at frame i + tau - 1: the node's tick on that frame.
    count = min(len(evaluated), len(ticked))
    assert count >= len(motion.positions) - meta.tau - meta.horizon
    observed = np.stack([o for o, _ in ticked[:count]])
    future = np.stack([f for _, f in ticked[:count]])
    np.testing.assert_allclose(observed, windows.observed[:count], atol=1e-6)
    np.testing.assert_allclose(future, evaluated[:count], atol=2e-5)
