"""Checkpoints: self-describing round trip, hostile files refused, mismatches named."""
import json

import numpy as np
import pytest
import torch
from bag_helpers import REPO
from model_helpers import chain_edges, make_meta, small_config

from ngc_ros.model.checkpoint import (
    CheckpointError,
    CheckpointMeta,
    CheckpointMismatch,
    load_model,
    read_checkpoint,
    save_checkpoint,
)
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner


def test_round_trip_restores_weights_metadata_and_outputs(tmp_path, tiny_checkpoint):
    model, meta = load_model(tiny_checkpoint)
    again_model, again_meta = load_model(save_checkpoint(tmp_path / 'again.pt', model, meta))
    assert again_meta == meta and meta.tau == 6 and meta.horizon == 4
    x = torch.randn(2, 6, 5, 3)
    with torch.no_grad():
        assert torch.equal(model(x).future, again_model(x).future)


def test_half_precision_storage_halves_the_file_and_stays_close(tmp_path):
    torch.manual_seed(0)
    config = small_config()
    model = NGCNet(config).eval()
    full = save_checkpoint(tmp_path / 'full.pt', model, make_meta(config))
    half = save_checkpoint(tmp_path / 'half.pt', model, make_meta(config), storage='float16')
    assert half.stat().st_size < 0.7 * full.stat().st_size
    state, _ = read_checkpoint(half)
    assert state['encoder.embedding.weight'].dtype == torch.float16
    loaded, _ = load_model(half)
    x = torch.randn(1, 6, 5, 3)
    with torch.no_grad():
        assert torch.allclose(model(x).future, loaded(x).future, atol=5e-2)


def test_int8_storage_quarters_the_matrices_within_half_a_step_of_each_weight(tmp_path):
    torch.manual_seed(0)
    config = small_config(num_joints=25, hidden_per_joint=8, edges=chain_edges(25))
    model = NGCNet(config).eval()
    meta = make_meta(config)
    full = save_checkpoint(tmp_path / 'full.pt', model, meta)
    small = save_checkpoint(tmp_path / 'int8.pt', model, meta, storage='int8')
    assert small.stat().st_size < 0.4 * full.stat().st_size
    blob = torch.load(small, weights_only=True)
    assert blob['format'] == 'ngc_ros.checkpoint/2'
    assert blob['state_dict']['encoder.lstm.weight_hh_l0'].dtype == torch.int8
    assert blob['state_dict']['encoder.lstm.bias_hh_l0'].dtype == torch.float16
    state, again = read_checkpoint(small)
    assert again == meta
    for name, weight in model.state_dict().items():
        if name in blob['scales']:
            # Per row: |w - q s| <= s / 2 with s = max|row| / 127.
            rows = weight.reshape(len(weight), -1)
            step = rows.abs().amax(dim=1) / 127
            error = (state[name].reshape(len(weight), -1) - rows).abs()
            assert state[name].dtype == torch.float32
            assert torch.all(error <= step[:, None] / 2 + 1e-7), name
    loaded, _ = load_model(small)
    x = torch.randn(2, 6, 25, 3)
    with torch.no_grad():
        assert torch.allclose(model(x).future, loaded(x).future, atol=2e-2)


def test_an_int8_file_with_missing_or_misfit_scales_is_refused(tmp_path):
    config = small_config(num_joints=25, edges=chain_edges(25))
    model = NGCNet(config).eval()
    path = save_checkpoint(tmp_path / 'int8.pt', model, make_meta(config), storage='int8')
    blob = torch.load(path, weights_only=True)
    name = next(iter(blob['scales']))
    for damage, message in (
            (lambda b: b.pop('scales'), 'without its scales'),
            (lambda b: b['scales'].pop(name), 'do not pair up'),
            (lambda b: b['scales'].__setitem__(name, torch.ones(3)), 'expected')):
        broken = {**blob, 'scales': dict(blob['scales'])}
        damage(broken)
        torch.save(broken, tmp_path / 'broken.pt')
        with pytest.raises(CheckpointError, match=message):
            load_model(tmp_path / 'broken.pt')
    with pytest.raises(ValueError, match='storage must be one of'):
        save_checkpoint(tmp_path / 'x.pt', model, make_meta(config), storage='int4')


def test_runner_applies_and_inverts_the_stored_normalisation(tiny_checkpoint):
    runner = ModelRunner.from_checkpoint(tiny_checkpoint)
    observed = np.random.default_rng(0).normal(size=(3, 6, 5, 3))
    with torch.no_grad():
        x = (torch.tensor(observed, dtype=torch.float32) - torch.tensor([0.1, -0.2, 0.3])) / 0.5
        x[..., 2] *= 2.0   # std of z is 0.25
        raw = runner.model(x)
    future = raw.future.double().numpy() * np.array([0.5, 0.5, 0.25]) + [0.1, -0.2, 0.3]
    out = runner.infer(observed)
    assert np.allclose(out.future, future, atol=1e-5)
    assert out.label_path.shape == (3, 6) and out.scores.shape == (3, 3)
    assert np.allclose(out.scores.sum(1), 1.0)
    assert np.array_equal(runner.classify(observed), out.label_path[:, -1])


class _Exploit:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, 'w'))


def test_a_pickle_that_would_run_code_is_refused_and_does_not_run(tmp_path):
    marker = tmp_path / 'pwned'
    path = tmp_path / 'evil.pt'
    torch.save({'format': 'ngc_ros.checkpoint/1', 'meta': '{}', 'state_dict': {},
                'payload': _Exploit(str(marker))}, path)
    with pytest.raises(CheckpointError, match='refused as unsafe.*global io.open') as refused:
        read_checkpoint(path)
    assert not marker.exists()
    for advice in ('weights_only', 'safe_globals', 'trust'):   # no way to load it anyway
        assert advice not in str(refused.value)


@pytest.mark.parametrize('content,message', [
    (b'not a checkpoint at all', 'not a readable'),
    (None, 'not found'),
])
def test_garbage_and_missing_files_are_refused(tmp_path, content, message):
    path = tmp_path / 'x.pt'
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(CheckpointError, match=message):
        read_checkpoint(path)


def test_foreign_torch_files_and_inconsistent_metadata_are_refused(tmp_path):
    foreign = tmp_path / 'foreign.pt'
    torch.save({'weights': torch.zeros(3)}, foreign)
    with pytest.raises(CheckpointError, match='not an ngc_ros checkpoint'):
        read_checkpoint(foreign)
    config = small_config()
    with pytest.raises(CheckpointError, match='joint names'):
        make_meta(config, joint_names=('a', 'b'))


def test_weights_that_do_not_fit_the_described_architecture_are_refused(tmp_path):
    config = small_config()
    path = save_checkpoint(tmp_path / 'm.pt', NGCNet(config), make_meta(config))
    blob = torch.load(path, weights_only=True)
    blob['state_dict']['encoder.embedding.weight'] = torch.zeros(2, 2)
    torch.save(blob, path)
    with pytest.raises(CheckpointError, match='wrong shape'):
        load_model(path)


def test_check_matches_names_every_differing_field(tiny_checkpoint):
    _, meta = read_checkpoint(tiny_checkpoint)
    meta.check_matches(tau=6, horizon=0, layout='test-chain')   # 0 = take checkpoint's
    with pytest.raises(CheckpointMismatch) as err:
        meta.check_matches(tau=50, horizon=25, layout='test-chain')
    assert 'tau: checkpoint has 6, configuration asks 50' in str(err.value)
    assert 'horizon: checkpoint has 4, configuration asks 25' in str(err.value)


def test_a_spread_round_trips_and_metadata_from_before_it_reads_as_radii_in_metres(tmp_path):
    config = small_config()
    spread = tuple((0.01 * (k + 1), 0.02) for k in range(config.horizon))
    radii = tuple(tuple((0.1,) * config.num_joints for _ in range(config.horizon)) for _ in '1')
    meta = make_meta(config, bound_levels=(0.9,), bound_radii=radii, bound_spread=spread)
    assert CheckpointMeta.from_json(meta.to_json()).bound_spread == spread
    old = json.loads(meta.to_json())
    del old['bound_spread']                      # written before the scale existed
    assert CheckpointMeta.from_json(json.dumps(old)).bound_spread == ()


#: A config as checkpoints wrote it before the architecture was split from the recipe:
#: the training settings inside, and the four removed flags at the values kept.
LEGACY_CONFIG_EXTRAS = {
    'loss_lambda': 0.4, 'huber_delta': 0.01, 'unit_penalty': False, 'unit_penalty_weight': 0.1,
    'crf_l2': 1e-4, 'learning_rate': 1e-3, 'lr_decay': 0.1, 'lr_step_epochs': 10,
    'batch_size': 16, 'epochs': 15, 'teacher_forcing_decay': 0.995,
    'teacher_forcing_start': 0.0, 'velocity_residual': False, 'scaled_attention': True,
    'weight_decay': 0.0, 'loss_from_joint': 0}


def test_metadata_from_before_the_recipe_split_reads_with_its_recipe_as_provenance():
    meta = make_meta(small_config(), training={'command': 'train ...'})
    old = json.loads(meta.to_json())
    old['config'].update(LEGACY_CONFIG_EXTRAS)
    read = CheckpointMeta.from_json(json.dumps(old))
    assert read.config == meta.config
    recipe = read.training['recipe']
    assert recipe['epochs'] == 15 and recipe['huber_delta'] == 0.01
    assert 'velocity_residual' not in recipe and read.training['command'] == 'train ...'


@pytest.mark.parametrize('flag,value', [('velocity_residual', True),
                                        ('scaled_attention', False)])
def test_a_checkpoint_using_a_removed_network_flag_is_refused_by_name(flag, value):
    old = json.loads(make_meta(small_config()).to_json())
    old['config'].update({**LEGACY_CONFIG_EXTRAS, flag: value})
    with pytest.raises(CheckpointError, match=f'removed: {flag}={value!r}'):
        CheckpointMeta.from_json(json.dumps(old))


def test_a_checkpoint_trained_with_a_retired_setting_loads_and_records_it():
    """weight_decay and loss_from_joint changed the training, not the network."""
    old = json.loads(make_meta(small_config()).to_json())
    old['config'].update({**LEGACY_CONFIG_EXTRAS, 'weight_decay': 1e-4, 'loss_from_joint': 2})
    read = CheckpointMeta.from_json(json.dumps(old))
    assert read.config == small_config()
    assert read.training['recipe']['weight_decay'] == 1e-4
    assert read.training['recipe']['loss_from_joint'] == 2


def test_the_network_config_refuses_recipe_names():
    for name in ('loss_lambda', 'epochs', 'batch_size', 'weight_decay'):
        with pytest.raises(ValueError, match='unknown NGCConfig fields'):
            small_config().replace(**{name: 1})


def test_the_shipped_checkpoints_written_before_the_split_still_load():
    for path in (REPO / 'ngc_ros' / 'resources' / 'default_model.pt',
                 *sorted((REPO / 'models').glob('*.pt'))):
        model, meta = load_model(path)
        assert meta.training['recipe']['epochs'] >= 1, path.name
        assert isinstance(model, NGCNet)


def test_metadata_json_is_deterministic_and_complete(tiny_checkpoint):
    _, meta = read_checkpoint(tiny_checkpoint)
    assert CheckpointMeta.from_json(meta.to_json()) == meta
    assert meta.to_json() == CheckpointMeta.from_json(meta.to_json()).to_json()
    for key in ('frame_period_s', 'class_names', 'joint_names', 'norm_mean', 'training'):
        assert f'"{key}"' in meta.to_json()


@pytest.mark.parametrize('edit,message', [
    (lambda m: m.update(norm_mean=[0.0, 0.0], norm_std=[1.0, 1.0]), 'must both have 3'),
    (lambda m: m.update(norm_mean=[float('nan'), 0.0, 0.0]), 'must be finite'),
    (lambda m: m['config'].update(tau=6.5), "\\['tau'\\] must be integers"),
    (lambda m: m.update(config='oops'), 'unreadable'),
    (lambda m: m.update(unknown_below_first=[0.5, 1.0]), 'unknown_below_first must lie'),
    (lambda m: m.update(bound_levels=[0.9], bound_radii=[[[0.1] * 5] * 4],
                        bound_spread=[[0.01, 0.1]] * 2), 'bound_spread must be horizon'),
    (lambda m: m.update(bound_levels=[0.9], bound_radii=[[[0.1] * 5] * 4],
                        bound_spread=[[0.0, 0.1]] * 4), 'bound_spread must be horizon'),
    (lambda m: m.update(bound_levels=[0.9], bound_radii=[[[0.1] * 5] * 4],
                        bound_spread=[["a", 0.1]] * 4), 'unreadable'),
])
def test_metadata_that_would_break_inference_is_refused_when_read(tmp_path, edit, message):
    config = small_config()
    path = save_checkpoint(tmp_path / 'm.pt', NGCNet(config), make_meta(config))
    blob = torch.load(path, weights_only=True)
    meta = json.loads(blob['meta'])
    edit(meta)
    blob['meta'] = json.dumps(meta)
    torch.save(blob, path)
    with pytest.raises(CheckpointError, match=message):
        read_checkpoint(path)
