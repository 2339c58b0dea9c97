"""Losses of eqs. 15-18: what a perfect predictor costs, and the scale lambda weighs."""
import math

import pytest
import torch
from model_helpers import small_config

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.crf import LinearChainCRF
from ngc_ros.model.losses import prediction_loss, recognition_loss
from ngc_ros.model.ngc import NGCNet


def z_scored_target(seed: int = 0) -> torch.Tensor:
    """Future frames as the trainer feeds them: z-scored, so neither unit norm nor metres."""
    return torch.randn(4, 6, 5, 3, generator=torch.Generator().manual_seed(seed))


def test_a_perfect_prediction_costs_nothing_with_the_default_loss():
    target = z_scored_target()
    config = NGCConfig()
    weight = config.unit_penalty_weight if config.unit_penalty else 0.0
    predicted = target.clone().requires_grad_(True)
    loss = prediction_loss(predicted, target, config.huber_delta, weight)
    loss.backward()
    assert float(loss.detach()) == 0.0
    assert float(predicted.grad.abs().max()) == 0.0


def test_the_unit_penalty_pulls_a_perfect_prediction_off_the_truth():
    """Why it is off by default: on z-scored data the truth is not a minimum of eq. 15."""
    target = z_scored_target()
    predicted = target.clone().requires_grad_(True)
    loss = prediction_loss(predicted, target, 1.0, penalty_weight=0.1)
    loss.backward()
    expected = 0.1 * (target.pow(2).sum(-1) - 1.0).pow(2).mean()
    assert float(loss.detach()) == pytest.approx(float(expected), rel=1e-6)
    assert float(loss.detach()) > 0.1
    # Descending the gradient moves the perfect prediction away from the truth.
    assert float(predicted.grad.norm()) > 0.0


def test_lambda_weighs_two_losses_of_comparable_scale():
    """An untrained model: per-frame CRF NLL ~ log C, not tau log C, next to the Huber term."""
    torch.manual_seed(0)
    config = small_config(tau=10, num_classes=4)
    model = NGCNet(config).train()
    observed, future = torch.randn(8, 10, 5, 3), torch.randn(8, 4, 5, 3)
    labels = torch.randint(0, 4, (8, 10))
    with torch.no_grad():
        terms = model.loss(observed, future, labels)
    assert 0.3 * math.log(4) < float(terms.recognition) < 3 * math.log(4)
    assert float(terms.total) == pytest.approx(
        0.4 * float(terms.prediction) + 0.6 * float(terms.recognition), rel=1e-6)


def test_recognition_loss_adds_the_l2_term_once():
    crf = LinearChainCRF(3)
    with torch.no_grad():
        crf.transitions.fill_(1.0)
        crf.start.fill_(2.0)
    emissions = torch.zeros(2, 5, 3)
    labels = torch.zeros(2, 5, dtype=torch.long)
    with torch.no_grad():
        plain = float(crf.negative_log_likelihood(emissions, labels))
        total = float(recognition_loss(crf, emissions, labels, 0.5))
    assert total == pytest.approx(plain + 0.25 * (9 * 1.0 + 3 * 4.0))


def test_loss_from_joint_leaves_the_first_joints_out_of_the_prediction_loss():
    """With loss_from_joint = 2 the model's prediction loss is eq. 15 over joints 2.. only:
    a target changed in joints 0-1 (exp-maps' root position and global rotation) costs
    nothing more, one changed in joint 2 does, and the value is the Huber of that slice."""
    torch.manual_seed(0)
    config = small_config(tau=10, num_classes=4).replace(loss_from_joint=2)
    model = NGCNet(config).eval()
    observed, future = torch.randn(3, 10, 5, 3), torch.randn(3, 4, 5, 3)
    labels = torch.zeros(3, 10, dtype=torch.long)
    with torch.no_grad():
        predicted = model(observed).future
        base = float(model.loss(observed, future, labels).prediction)
        global_moved = future.clone()
        global_moved[:, :, :2] += 5.0
        local_moved = future.clone()
        local_moved[:, :, 2] += 5.0
        assert float(model.loss(observed, global_moved, labels).prediction) == base
        assert float(model.loss(observed, local_moved, labels).prediction) > base + 1.0
    expected = prediction_loss(predicted[:, :, 2:], future[:, :, 2:], config.huber_delta)
    assert base == pytest.approx(float(expected), rel=1e-6)


@pytest.mark.parametrize('value', [-1, 5])
def test_loss_from_joint_must_leave_a_joint_to_score(value):
    with pytest.raises(ValueError, match='loss_from_joint must lie in 0..4'):
        small_config().replace(loss_from_joint=value)
