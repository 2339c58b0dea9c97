"""Losses of eqs. 15-18: what a perfect predictor costs, and the scale lambda weighs."""
import math

import pytest
import torch
from model_helpers import small_config

from ngc_ros.model.crf import LinearChainCRF
from ngc_ros.model.losses import LossConfig, prediction_loss, recognition_loss
from ngc_ros.model.ngc import NGCNet


def z_scored_target(seed: int = 0) -> torch.Tensor:
    """Future frames as the trainer feeds them: z-scored, so neither unit norm nor metres."""
    return torch.randn(4, 6, 5, 3, generator=torch.Generator().manual_seed(seed))


def test_a_perfect_prediction_costs_nothing_with_the_default_loss():
    target = z_scored_target()
    config = LossConfig()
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
        terms = model.loss(observed, future, labels, LossConfig())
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


def test_the_model_loss_is_eq_15_and_16_with_the_settings_it_is_given():
    """Huber with the given delta over every joint, the CRF's NLL with the given alpha,
    weighed by the given lambda: each setting reaches its term."""
    torch.manual_seed(0)
    model = NGCNet(small_config(tau=10, num_classes=4)).eval()
    observed, future = torch.randn(3, 10, 5, 3), torch.randn(3, 4, 5, 3)
    labels = torch.zeros(3, 10, dtype=torch.long)
    settings = LossConfig(loss_lambda=0.25, huber_delta=0.5, crf_l2=0.3)
    with torch.no_grad():
        out = model(observed)
        terms = model.loss(observed, future, labels, settings)
        huber = prediction_loss(out.future, future, 0.5)
        nll = recognition_loss(model.action_decoder.crf, out.emissions, labels, 0.3)
    assert float(terms.prediction) == pytest.approx(float(huber), rel=1e-6)
    assert float(terms.recognition) == pytest.approx(float(nll), rel=1e-6)
    assert float(terms.total) == pytest.approx(0.25 * float(huber) + 0.75 * float(nll),
                                               rel=1e-6)


@pytest.mark.parametrize('settings,message', [
    (dict(loss_lambda=-0.1), r'loss_lambda must lie in \[0, 1\]'),
    (dict(huber_delta=0.0), 'huber_delta must be > 0')])
def test_the_loss_settings_refuse_values_no_loss_can_use(settings, message):
    with pytest.raises(ValueError, match=message):
        LossConfig(**settings)
