"""The label_* parameters: one schema, checked like the others, reaching the core."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from model_helpers import make_meta, small_config

from ngc_ros.bags.offline_replay import load_parameters
from ngc_ros.core.predictor_core import Frame
from ngc_ros.data.taxonomy import UNKNOWN
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet
from ngc_ros.pipeline.parameters import PredictorParameters, StartupError, parameters_from_values
from ngc_ros.pipeline.tick import PredictionPipeline, build_core

MS = 1_000_000


def test_defaults():
    p = PredictorParameters()
    assert (p.label_dwell_s, p.label_evidence_power, p.label_unknown_below) == (1.0, 0.5, -1.0)
    assert (p.label_sure_above, p.label_sure_dwell_s) == (1.0, 0.2)     # never sure
    assert p.label_travel_speed == 0.0                                  # never by travel
    assert p.problems() == []


@pytest.mark.parametrize(('name', 'value'), [
    ('label_dwell_s', -0.1), ('label_dwell_s', float('inf')), ('label_dwell_s', float('nan')),
    ('label_evidence_power', 0.0), ('label_evidence_power', 1.01),
    ('label_evidence_power', float('nan')),
    ('label_unknown_below', 1.0), ('label_unknown_below', float('-inf')),
    ('label_unknown_below', float('nan')),
    ('label_sure_above', 0.0), ('label_sure_above', 1.01), ('label_sure_above', float('nan')),
    ('label_sure_dwell_s', -0.1), ('label_sure_dwell_s', float('inf')),
    ('label_travel_speed', -0.1), ('label_travel_speed', 10.5),
    ('label_travel_speed', float('nan')),
])
def test_an_unusable_value_is_one_line_naming_it(name, value):
    with pytest.raises(StartupError) as caught:
        parameters_from_values({name: value}, print)
    text = str(caught.value)
    assert text.startswith(f'invalid parameters: {name} ') and '\n' not in text


@pytest.mark.parametrize(('name', 'value'), [('label_dwell_s', 0.0),
                                             ('label_evidence_power', 1.0),
                                             ('label_unknown_below', 0.0),
                                             ('label_unknown_below', -3.0),
                                             ('label_unknown_below', 0.95),
                                             ('label_sure_above', 1.0),
                                             ('label_sure_dwell_s', 0.0),
                                             ('label_travel_speed', 0.0),
                                             ('label_travel_speed', 10.0)])
def test_the_edges_of_the_ranges_are_usable(name, value):
    assert getattr(parameters_from_values({name: value}, print), name) == value


def test_an_int_is_refused_as_the_node_refuses_it():
    with pytest.raises(StartupError, match='label_dwell_s must be of type float'):
        parameters_from_values({'label_dwell_s': 1}, print)


def test_replay_takes_them_from_a_params_file(tmp_path):
    params_file = tmp_path / 'p.yaml'
    params_file.write_text('predictor:\n  ros__parameters:\n    label_dwell_s: 1.5\n'
                           '    label_evidence_power: 0.25\n    label_unknown_below: 0.3\n')
    p = load_parameters(params_file)
    assert (p.label_dwell_s, p.label_evidence_power, p.label_unknown_below) == (1.5, 0.25, 0.3)


def test_the_early_switches_reach_the_cores_filters_at_start_and_when_retuned(tmp_path):
    torch.manual_seed(0)
    config = small_config()
    path = save_checkpoint(tmp_path / 'm.pt', NGCNet(config).eval(), make_meta(config))
    params = PredictorParameters(model_path=str(path), label_sure_above=0.9,
                                 label_sure_dwell_s=0.3, label_travel_speed=0.4)
    pipeline = PredictionPipeline(build_core(params))
    running = pipeline.core.new_label_filter()
    assert (running.settings.sure_above, running.settings.sure_dwell_s,
            running.settings.travel_speed) == (0.9, 0.3, 0.4)
    pipeline.retune(dataclasses.replace(params, label_sure_above=0.97, label_sure_dwell_s=0.1,
                                        label_travel_speed=0.6))
    settings = pipeline.core.new_label_filter().settings
    assert (settings.sure_above, settings.sure_dwell_s, settings.travel_speed) == (
        0.97, 0.1, 0.6)


@pytest.mark.parametrize(('setting', 'unknown'), [(-1.0, True), (0.0, False)])
def test_a_negative_floor_takes_the_checkpoints(tmp_path, setting, unknown):
    torch.manual_seed(0)
    config = small_config()
    path = save_checkpoint(tmp_path / 'm.pt', NGCNet(config).eval(),
                           make_meta(config, unknown_below=0.99))  # 3 classes: never reached
    core = build_core(PredictorParameters(model_path=str(path), label_unknown_below=setting))
    labels = []
    for k in range(15):
        stamp = 1_000 * MS + k * 33 * MS
        joints = np.array([[0, 0, 1], [0, 0.1, 1], [0, -0.1, 1], [0.01 * k, 0, 1.5],
                           [0, 0.2, 0.5]], float)
        core.push(0, Frame(stamp, joints, 'cam'))
        prediction = core.step(0)
        if prediction is not None:
            labels.append(prediction.label)
    assert labels and all((label == UNKNOWN) == unknown for label in labels)
