"""Training: the loss goes down, a fixed seed repeats, resume continues exactly."""
import csv

import numpy as np
import pytest
import torch
from model_helpers import small_config
from training_helpers import make_trainer

from ngc_ros.model.checkpoint import CheckpointError, load_model
from ngc_ros.training.recipe import TrainingConfig
from ngc_ros.training.trainer import NEAR_BEST_ACCURACY, best_epoch, epoch_checkpoint_name

#: Real trainings: run again on a second float path by scripts/test.sh (pytest.ini).
pytestmark = pytest.mark.trains


@pytest.mark.skipif(not torch.cuda.is_available(), reason='torch sees no CUDA GPU (untested here)')
def test_training_on_the_gpu_follows_the_cpu_within_tolerance(tmp_path):
    """Two epochs from the same seed on both devices: the same losses to float tolerance.

    Free-running (no teacher-forcing coins, which each device's generator would draw
    differently) and cuDNN without TF32, so that both devices compute in float32."""
    rows = {}
    for device in ('cpu', 'cuda'):
        torch.manual_seed(0)
        trainer = make_trainer(tmp_path / device, epochs=2, device=device,
                               teacher_forcing_start=0.0)
        with torch.backends.cudnn.flags(enabled=True, allow_tf32=False):
            rows[device] = trainer.run()
    for cpu, gpu in zip(rows['cpu'], rows['cuda'], strict=True):
        for key in ('train_total', 'val_pred', 'val_error'):
            assert gpu[key] == pytest.approx(cpu[key], rel=1e-3), key


def test_a_short_run_lowers_the_loss_and_writes_every_artefact(tmp_path):
    torch.manual_seed(0)
    rows = make_trainer(tmp_path).run()
    assert len(rows) == 4
    assert rows[-1]['train_total'] < 0.9 * rows[0]['train_total']
    assert rows[-1]['val_total'] < rows[0]['val_total']
    # lr decays x0.1 every lr_step_epochs (3 here); teacher forcing 0.995^epoch.
    assert [r['lr'] for r in rows] == pytest.approx([5e-3, 5e-3, 5e-3, 5e-4])
    assert [r['teacher_forcing'] for r in rows] == pytest.approx([0.995 ** e for e in range(4)])
    with open(tmp_path / 'log.csv') as f:
        assert [int(r['epoch']) for r in csv.DictReader(f)] == [1, 2, 3, 4]
    assert (tmp_path / 'loss.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    model, meta = load_model(tmp_path / 'model.pt')
    assert meta.tau == 6 and meta.training['recipe']['epochs'] == 4
    assert model.config == meta.config


def test_best_checkpoint_is_the_epoch_with_the_lowest_validation_error(tmp_path):
    trainer = make_trainer(tmp_path, epochs=5)
    rows = trainer.run()
    errors = [r['val_error'] for r in rows]
    best = int(np.argmin(errors))
    model, _ = load_model(tmp_path / 'best.pt')
    # best.pt gives exactly the validation error logged for that epoch.
    trainer.model.load_state_dict(model.state_dict())
    assert trainer.evaluate()['val_error'] == pytest.approx(errors[best], rel=1e-6)
    if best != len(rows) - 1:
        assert not torch.equal(_weights(tmp_path / 'best.pt')['motion_decoder.output.weight'],
                               _weights(tmp_path / 'model.pt')['motion_decoder.output.weight'])


def test_best_epoch_picks_the_lowest_value_of_the_chosen_column_latest_on_ties():
    rows = [{'val_error': e, 'val_total': t} for e, t in ((3, 9), (1, 8), (2, 5), (1, 7))]
    assert best_epoch(rows) == 4                 # val_error 1 at epochs 2 and 4: the latest
    assert best_epoch(rows, 'val_total') == 3
    with pytest.raises(ValueError, match='select_by must be one of'):
        best_epoch(rows, 'val_accuracy')


def test_the_error_near_the_best_accuracy_skips_epochs_whose_labels_lag_behind():
    """The lowest val_error among the epochs within 0.01 of the run's best accuracy,
    latest on ties; epochs further below are not chosen however low their error."""
    rows = [{'val_error': e, 'val_accuracy': a} for e, a in (
        (0.5, 0.80), (0.3, 0.795), (0.9, 0.81), (0.1, 0.70), (0.3, 0.805))]
    assert best_epoch(rows, NEAR_BEST_ACCURACY) == 5      # 2 (0.795) and 4 are too far below
    assert best_epoch(rows[:2], NEAR_BEST_ACCURACY) == 2  # before epoch 3 raised the best
    assert best_epoch(rows[:4], NEAR_BEST_ACCURACY) == 1
    assert best_epoch(rows) == 4                          # the error alone
    # The logs of the embedded default model (seed 0) and of seed 1 of its recipe
    # (docs/runs/default_people_model/, default_slowed_walkers/seed1_log.csv), rounded:
    # the error alone would take epoch 3 of seed 0 (2 points below the best accuracy).
    seed0 = [{'val_error': e, 'val_accuracy': a} for e, a in (
        (0.036831, 0.6924), (0.036068, 0.7291), (0.035007, 0.7566), (0.035139, 0.7587),
        (0.035016, 0.7777))]
    seed1 = [{'val_error': e, 'val_accuracy': a} for e, a in (
        (0.037603, 0.6790), (0.036472, 0.7168), (0.035935, 0.7429), (0.036010, 0.7710),
        (0.035527, 0.7637))]
    assert best_epoch(seed0) == 3 and best_epoch(seed0, NEAR_BEST_ACCURACY) == 5
    assert best_epoch(seed1, NEAR_BEST_ACCURACY) == 5


def test_an_earlier_epoch_that_becomes_the_best_is_copied_to_best_pt(tmp_path, monkeypatch):
    """Scripted columns (as below): epoch 2 is the best after epoch 2; epoch 3's higher
    accuracy leaves out epoch 2, so epoch 1 becomes the best and best.pt its kept file."""
    with pytest.raises(ValueError, match='needs keep_epochs'):
        make_trainer(tmp_path / 'no', select_by=NEAR_BEST_ACCURACY)
    trainer = make_trainer(tmp_path, epochs=4, seed=1, select_by=NEAR_BEST_ACCURACY,
                           keep_epochs=True)
    scripted = {'val_accuracy': [0.80, 0.795, 0.81, 0.70], 'val_error': [0.5, 0.3, 0.9, 0.1]}
    measured = trainer.evaluate
    held = []

    def evaluate():
        if trainer.epoch:
            held.append(_weights(tmp_path / 'best.pt'))
        row = measured()
        row.update({column: values[trainer.epoch] for column, values in scripted.items()})
        return row

    def same(a, b):
        return all(torch.equal(x, y) for x, y in zip(a.values(), b.values(), strict=True))

    monkeypatch.setattr(trainer, 'evaluate', evaluate)
    trainer.run()
    kept = {e: _weights(tmp_path / epoch_checkpoint_name(e)) for e in range(1, 5)}
    assert not any(same(kept[a], kept[b]) for a, b in ((1, 2), (1, 4)))  # the epochs differ
    # best.pt after epochs 1, 2 and 3, then at the end: epochs 1, 2, 1, 1.
    assert [same(w, kept[e]) for w, e in zip(held, (1, 2, 1), strict=True)] == [True] * 3
    assert same(_weights(tmp_path / 'best.pt'), kept[1])


def test_selection_by_the_joint_loss_keeps_that_epoch_and_every_epoch_on_request(
        tmp_path, monkeypatch):
    """The validation columns are scripted (the joint loss lowest at epoch 2, the error at
    epoch 4), so which file best.pt must be does not depend on a CPU's float path; the
    weights are the run's own."""
    trainer = make_trainer(tmp_path, epochs=5, seed=1, select_by='val_total', keep_epochs=True)
    scripted = {'val_total': [0.5, 0.2, 0.4, 0.3, 0.6], 'val_error': [0.5, 0.4, 0.3, 0.1, 0.2]}
    measured = trainer.evaluate

    def evaluate():
        row = measured()
        row.update({column: values[trainer.epoch] for column, values in scripted.items()})
        return row

    monkeypatch.setattr(trainer, 'evaluate', evaluate)
    rows = trainer.run()
    assert best_epoch(rows, 'val_total') == 2 and best_epoch(rows, 'val_error') == 4
    kept = sorted(p.name for p in tmp_path.glob('epoch_*.pt'))
    assert kept == [epoch_checkpoint_name(e) for e in range(1, 6)] == [
        'epoch_001.pt', 'epoch_002.pt', 'epoch_003.pt', 'epoch_004.pt', 'epoch_005.pt']
    # best.pt is the kept file of the chosen epoch, not the latest; the last kept is model.pt.
    best = _weights(tmp_path / 'best.pt')
    assert all(torch.equal(a, b) for a, b in zip(
        best.values(), _weights(tmp_path / epoch_checkpoint_name(2)).values(), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(
        best.values(), _weights(tmp_path / 'model.pt').values(), strict=True))
    monkeypatch.setattr(trainer, 'evaluate', measured)
    last = rows[-1]['val_pred'], rows[-1]['val_rec']
    for name in ('model.pt', epoch_checkpoint_name(5)):
        model, _ = load_model(tmp_path / name)
        trainer.model.load_state_dict(model.state_dict())
        again = trainer.evaluate()
        assert (again['val_pred'], again['val_rec']) == pytest.approx(last, rel=1e-6)


def test_the_untrained_decoder_predicts_zero_velocity(tmp_path):
    trainer = make_trainer(tmp_path)
    observed = torch.randn(3, 6, 5, 3)
    with torch.no_grad():
        future = trainer.model.eval()(observed).future
    torch.testing.assert_close(future, observed[:, -1:].expand(-1, 4, -1, -1), rtol=0, atol=0)


def _weights(path):
    model, _ = load_model(path)
    return model.state_dict()


def test_same_seed_same_weights_and_resume_continues_exactly(tmp_path):
    make_trainer(tmp_path / 'a').run()
    make_trainer(tmp_path / 'b').run()
    make_trainer(tmp_path / 'c').run(epochs=2)
    resumed = make_trainer(tmp_path / 'c', resume=True)
    assert resumed.epoch == 2
    resumed.run()
    # A finished 2-epoch run extended to 4 by resuming with more epochs.
    make_trainer(tmp_path / 'd', epochs=2).run()
    extended = make_trainer(tmp_path / 'd', epochs=4, resume=True)
    assert extended.epoch == 2
    extended.run()
    a, b, c, d = (_weights(tmp_path / name / 'model.pt') for name in 'abcd')
    for other in (b, c, d):
        assert all(torch.equal(a[k], other[k]) for k in a)
    assert len(resumed.rows) == 4 and len(extended.rows) == 4
    assert [r['lr'] for r in extended.rows] == pytest.approx([5e-3, 5e-3, 5e-3, 5e-4])
    assert load_model(tmp_path / 'd' / 'model.pt')[1].training['recipe']['epochs'] == 4


def test_resume_refuses_a_missing_state_another_configuration_or_other_data(tmp_path):
    with pytest.raises(CheckpointError, match='no training state'):
        make_trainer(tmp_path / 'none', resume=True)
    make_trainer(tmp_path / 'x', epochs=1).run()
    for change in ({'loss_lambda': 0.5}, {'hidden_per_joint': 4}, {'lr_step': 2}):
        with pytest.raises(CheckpointError, match='another configuration'):
            make_trainer(tmp_path / 'x', epochs=9, resume=True, **change)
    # The same configuration on other windows (e.g. --refit added): not a continuation.
    with pytest.raises(CheckpointError, match=r'other windows \(sine windows; now refit\)'):
        make_trainer(tmp_path / 'x', epochs=9, resume=True, data='refit')


@pytest.mark.parametrize('change,message', [
    ({'action_kernel': 4}, 'action_kernel must be a positive odd number'),
    ({'qk_gcn_dims': (4, 0)}, 'qk_gcn_dims values must all be >= 1'),
    ({'value_gcn_dims': (0, 3)}, 'value_gcn_dims values must all be >= 1'),
    ({'action_dims_per_joint': (8, -1)}, 'action_dims_per_joint values must all be >= 1'),
])
def test_the_config_refuses_values_that_cannot_build_a_network(change, message):
    with pytest.raises(ValueError, match=message):
        small_config(**change)
    assert small_config(action_kernel=5).action_kernel == 5


@pytest.mark.parametrize('change,message', [
    ({'lr_step_epochs': 0}, 'lr_step_epochs must be >= 1'),
    ({'batch_size': 0}, 'batch_size must be >= 1'),
    ({'learning_rate': 0.0}, 'learning_rate must be > 0'),
    ({'teacher_forcing_decay': 0.0}, r'teacher_forcing_decay must lie in \(0, 1\]'),
    ({'teacher_forcing_decay': 1.01}, r'teacher_forcing_decay must lie in \(0, 1\]'),
    ({'teacher_forcing_start': -0.1}, r'teacher_forcing_start must lie in \[0, 1\]'),
    ({'grad_clip': -1.0}, 'grad_clip must be >= 0'),
    ({'loss_lambda': 1.5}, r'loss_lambda must lie in \[0, 1\]'),
    ({'huber_delta': 0.0}, 'huber_delta must be > 0'),
    ({'crf_l2': -1e-4}, 'crf_l2 must be >= 0'),
    ({'weight_decay': 1e-4}, r"unknown training settings: \['weight_decay'\]"),
])
def test_the_recipe_refuses_values_that_cannot_train(change, message):
    with pytest.raises(ValueError, match=message):
        TrainingConfig.from_dict(change)
    assert TrainingConfig.from_dict({'teacher_forcing_decay': 1.0}).teacher_forcing_decay == 1.0


def test_the_recipe_is_flat_in_files_and_records_and_round_trips():
    recipe = TrainingConfig.from_dict({'loss_lambda': 0.7, 'epochs': 3, 'crf_l2': 0.0})
    assert recipe.loss.loss_lambda == 0.7 and recipe.loss.crf_l2 == 0.0 and recipe.epochs == 3
    flat = recipe.to_dict()
    assert flat['loss_lambda'] == 0.7 and 'loss' not in flat
    assert TrainingConfig.from_dict(flat) == recipe
    # A record that predates a setting counts it at its default; epochs may be allowed.
    record = {k: v for k, v in flat.items() if k != 'grad_clip'}
    assert recipe.differences(record) == []
    assert recipe.differences({**flat, 'epochs': 9}, allowed=('epochs',)) == []
    assert recipe.differences({**flat, 'loss_lambda': 0.4}) == ['loss_lambda: 0.4 -> 0.7']
    # A run recorded with a retired setting at another value than its neutral one.
    assert recipe.differences({**flat, 'weight_decay': 0.0, 'loss_from_joint': 0}) == []
    assert recipe.differences({**flat, 'weight_decay': 1e-4}) == [
        'weight_decay: 0.0001 (no longer a setting)']


def test_the_run_records_its_recipe_in_every_checkpoint(tmp_path):
    trainer = make_trainer(tmp_path, epochs=1, loss_lambda=0.6)
    trainer.run()
    recorded = load_model(tmp_path / 'model.pt')[1].training['recipe']
    assert recorded == trainer.recipe.to_dict() and recorded['loss_lambda'] == 0.6


def test_training_only_the_recognition_branch_keeps_every_other_weight_and_statistic(
        tmp_path):
    """From a trained network, a run that trains only ``action_decoder`` changes its
    weights but no other parameter or batch-norm statistic: the predicted futures are
    bit for bit the starting network's."""
    first = make_trainer(tmp_path / 'first', epochs=1)
    first.run()
    start = {k: v.clone() for k, v in first.model.state_dict().items()}
    head = make_trainer(tmp_path / 'head', epochs=2, initial_state=start,
                        train_only='action_decoder', loss_lambda=0.0)
    head.run()
    after = head.model.state_dict()
    frozen = [k for k in start if not k.startswith('action_decoder.')]
    assert any('running_mean' in k for k in frozen)
    for key in frozen:
        assert torch.equal(after[key], start[key]), key
    assert any(not torch.equal(after[k], start[k]) for k in start if k not in frozen)
    observed = torch.randn(6, 6, 5, 3)      # (B, tau, N, 3) of small_config
    first.model.eval()
    head.model.eval()
    assert torch.equal(first.model(observed).future, head.model(observed).future)
    assert not torch.equal(first.model(observed).emissions, head.model(observed).emissions)
