"""One validation of every parameter: each number finite and in its documented range,
the device parsed, the model a regular readable file; refused in one line naming the
parameter, the value and the range, at start-up (node and replay alike) and for a set
while the node runs. The values are those that broke the node before (issue 28)."""
from __future__ import annotations

import math
from dataclasses import fields

import pytest
from bag_helpers import REPO

from ngc_ros.bags.errors import ConfigurationError
from ngc_ros.bags.offline_replay import load_parameters
from ngc_ros.pipeline.parameters import (
    PredictorParameters,
    StartupError,
    parameters_from_values,
    read_only_reason,
    runtime_refusal,
    usable_cores,
)

INF = math.inf
#: (parameter, value) that passed the old `> 0` / `>= 0` checks and then broke the node:
#: every tick failing, the worker thread dying, a timer at 0 s, a raw traceback.
BROKE_THE_NODE = [
    ('max_gap_s', INF), ('max_gap_s', 1e-12),
    ('marker_lifetime_s', INF), ('marker_lifetime_s', 1e12),
    ('diagnostics_rate_hz', 1e-12), ('diagnostics_rate_hz', INF),
    ('inference_threads', 1_000_000),
    ('tick_rate_hz', INF), ('tick_rate_hz', 1e-12),
    ('qos_depth', 10**12),
    ('device', 'cuda:99999999999999999999'),
    ('model_path', '/dev/zero'),
]


def refusal(name: str, value: object) -> str:
    """The one-line start-up refusal of ``name: value``."""
    with pytest.raises(StartupError) as caught:
        parameters_from_values({name: value}, pytest.fail)
    return str(caught.value)


@pytest.mark.parametrize(('name', 'value'), BROKE_THE_NODE)
def test_values_that_broke_the_node_are_refused_in_one_line(name, value):
    text = refusal(name, value)
    assert text.startswith(f'invalid parameters: {name} must be ') and '\n' not in text
    assert text.endswith(f'(got {value!r})')


@pytest.mark.parametrize(('name', 'value', 'line'), [
    ('max_gap_s', INF, 'max_gap_s must be in [0.002, 3600] s (got inf)'),
    ('marker_lifetime_s', 1e12,
     'marker_lifetime_s must be in [0, 2147483647] s (got 1000000000000.0)'),
    ('diagnostics_rate_hz', 1e-12,
     'diagnostics_rate_hz must be in [0.001, 1000] Hz (got 1e-12)'),
    ('qos_depth', 10**12, 'qos_depth must be in [1, 10000] (got 1000000000000)'),
    ('inference_threads', 1_000_000,
     f'inference_threads must be in [0, {usable_cores()}] (got 1000000)'),
    ('max_abs_coord_m', 0.0, 'max_abs_coord_m must be in (0, 10000] m (got 0.0)'),
    ('label_dwell_s', INF, 'label_dwell_s must be in [0, 3600] s (got inf)'),
        ('label_dwell_s', 1e300, 'label_dwell_s must be in [0, 3600] s (got 1e+300)'),
])
def test_the_refusal_states_the_range(name, value, line):
    assert refusal(name, value) == f'invalid parameters: {line}'


@pytest.mark.parametrize(('name', 'value'), [
    ('max_gap_s', 0.0019), ('max_gap_s', 3600.5), ('max_gap_s', math.nan),
    ('marker_lifetime_s', -0.1), ('marker_lifetime_s', 2147483648.0),
    ('tick_rate_hz', 0.0009), ('tick_rate_hz', 1000.5), ('tick_rate_hz', -INF),
    ('diagnostics_rate_hz', 0.0), ('diagnostics_rate_hz', math.nan),
    ('qos_depth', 0), ('qos_depth', 10_001), ('qos_depth', 10**400),
    ('inference_threads', -1),
    ('max_abs_coord_m', 10_000.5), ('max_abs_coord_m', INF), ('max_abs_coord_m', -1.0),
    ('tau', -1), ('horizon', 10_001),
    ('blend_half_life_s', 0.0), ('label_evidence_power', 0.0),
    ('device', 'cuda:128'), ('device', 'cuda:00'), ('device', 'cuda:' + '9' * 5000),
])
def test_values_beyond_the_ranges_are_refused(name, value):
    assert refusal(name, value).startswith(f'invalid parameters: {name} must be ')


@pytest.mark.parametrize(('name', 'value'), [
    ('max_gap_s', 0.002), ('max_gap_s', 3600.0),
    ('marker_lifetime_s', 0.0), ('marker_lifetime_s', 2147483647.0),
    ('tick_rate_hz', 0.001), ('tick_rate_hz', 1000.0),
    ('diagnostics_rate_hz', 0.001), ('diagnostics_rate_hz', 1000.0),
    ('qos_depth', 1), ('qos_depth', 10_000),
    ('inference_threads', 0), ('inference_threads', usable_cores()),
    ('max_abs_coord_m', 10_000.0), ('tau', 10_000),
    ('device', 'cuda:127'), ('device', 'cuda:0'),
])
def test_the_edges_of_the_ranges_are_accepted(name, value):
    assert getattr(parameters_from_values({name: value}, pytest.fail), name) == value


def test_the_defaults_are_accepted():
    assert PredictorParameters().problems() == []
    assert parameters_from_values({}, pytest.fail) == PredictorParameters()


@pytest.mark.parametrize(('path', 'why'), [
    ('/dev/zero', 'a character device, not a regular file'),
    ('DIR', 'a directory, not a regular file'),
    ('DIR/absent.pt', 'no such file'),
])
def test_model_path_must_be_a_regular_readable_file(tmp_path, path, why):
    path = path.replace('DIR', str(tmp_path))
    assert refusal('model_path', path) == (
        "invalid parameters: model_path must be '' (the embedded default model) or a "
        f'regular readable file: {why} (got {path!r})')


def test_a_checkpoint_file_is_accepted(tiny_checkpoint):
    assert parameters_from_values({'model_path': str(tiny_checkpoint)}, pytest.fail
                                  ).model_path == str(tiny_checkpoint)


def test_replay_refuses_them_from_a_params_file_before_loading_anything(tmp_path):
    params_file = tmp_path / 'p.yaml'
    params_file.write_text('predictor:\n  ros__parameters:\n    max_gap_s: .inf\n'
                           '    model_path: /dev/zero\n')
    with pytest.raises(ConfigurationError) as caught:
        load_parameters(params_file)
    text = str(caught.value)
    assert 'model_path must be' in text and 'max_gap_s must be in [0.002, 3600] s' in text
    assert '\n' not in text


def test_a_runtime_set_is_answered_by_the_same_validation():
    assert runtime_refusal({'diagnostics_rate_hz': 1e-12}) == (
        'diagnostics_rate_hz must be in [0.001, 1000] Hz (got 1e-12)')
    assert runtime_refusal({'label_dwell_s': 1e300}) == (
        'label_dwell_s must be in [0, 3600] s (got 1e+300)')
    assert runtime_refusal({'max_bodies_per_message': 0}).startswith(
        'max_bodies_per_message must be in [1, 32]')
    assert 'must be of type float' in runtime_refusal({'marker_lifetime_s': 1})
    assert runtime_refusal({'publish_markers': False, 'marker_lifetime_s': 2.0,
                            'diagnostics_rate_hz': 5.0, 'label_dwell_s': 0.25,
                            'label_evidence_power': 1.0, 'label_unknown_below': 0.3,
                            'max_bodies_per_message': 4}) is None
    assert runtime_refusal({'use_sim_time': True}) is None   # rclpy's own: settable


def test_read_only_parameters_are_refused_with_their_reason():
    assert runtime_refusal({'qos_depth': 20}) == (
        'qos_depth is read-only (the subscription, publishers, their topics and QoS are '
        'made at start-up): restart the node with the new value to change it')
    assert runtime_refusal({'max_gap_s': 0.3}).startswith(
        'max_gap_s is read-only (it shapes every frame the buffers hold')
    assert runtime_refusal({'torch_threads': 2}).startswith('torch_threads is read-only (')


def test_which_parameters_are_settable_at_runtime():
    """The ones a user tunes while watching; every other one says why it is not."""
    settable = {spec.name for spec in fields(PredictorParameters)
                if read_only_reason(spec.name) is None}
    assert settable == {'publish_markers', 'bound_markers', 'marker_lifetime_s',
                        'diagnostics_rate_hz',
                        'label_dwell_s', 'label_evidence_power', 'label_unknown_below',
                        'label_sure_above', 'label_sure_dwell_s', 'label_travel_speed',
                        'max_bodies_per_message'}
    for spec in fields(PredictorParameters):
        reason = read_only_reason(spec.name)
        expected = ('; settable at runtime' if reason is None
                    else f'; read-only: {reason}, restart the node to change it')
        assert spec.metadata['doc'].endswith(expected), spec.name


def _ranged() -> dict[str, str]:
    """Each numeric parameter and its range as the schema states it."""
    return {spec.name: str(spec.metadata['within']) for spec in fields(PredictorParameters)
            if spec.metadata['within'] is not None}


def test_every_number_has_a_range_stated_in_its_description():
    numbers = {spec.name for spec in fields(PredictorParameters)
               if type(spec.default) in (int, float)}
    assert set(_ranged()) == numbers
    for spec in fields(PredictorParameters):
        if spec.name in numbers:
            assert f'({_ranged()[spec.name]});' in spec.metadata['doc'], spec.name


def test_params_yaml_states_each_range():
    """params/predictor.yaml's comment of each numeric parameter gives the same range
    (the cores as N: the file is written for any machine)."""
    lines = (REPO / 'params' / 'predictor.yaml').read_text().splitlines()
    for name, text in _ranged().items():
        if name == 'inference_threads':
            text = 'in [0, N]'
        start = next(k for k, line in enumerate(lines) if line.startswith(f'    {name}:'))
        assert f'range {text}' in _comment(lines, start), name


def _comment(lines: list[str], start: int) -> str:
    """The comment of the parameter on ``lines[start]``, continuation lines (indented
    further, nothing but a comment) joined, whitespace collapsed."""
    parts = [lines[start].partition('#')[2]]
    for line in lines[start + 1:]:
        if not line.startswith(' ' * 10) or not line.strip().startswith('#'):
            break
        parts.append(line.strip()[1:])
    return ' '.join(' '.join(parts).split())
