"""Training losses (eqs. 15-18).

L_pred: Huber (smooth L1 with threshold beta) plus the unit-norm penalty
gamma_p (x^2 + y^2 + z^2 - 1)^2 on the predicted coordinates, which only makes
sense for unit-scale angle data and is switchable for positions in metres.
L_rec: CRF negative log-likelihood plus alpha/2 ||omega||^2.
L = lambda L_pred + (1 - lambda) L_rec; at lambda = 1 (0) the other branch is
not evaluated at all, so no gradient can leak through it. Their settings are
:class:`LossConfig`, part of the training recipe, not of the network.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch
from torch.nn import functional as F

from ngc_ros.model.crf import LinearChainCRF


@dataclass(frozen=True)
class LossConfig:
    """The settings of eqs. 15-18 (paper defaults)."""

    loss_lambda: float = 0.4        # L = lambda L_pred + (1 - lambda) L_rec
    huber_delta: float = 1.0        # beta of eq. 15
    #: gamma_p (x^2+y^2+z^2-1)^2 of eq. 15. Off by default: it assumes unit-norm
    #: coordinates, which neither z-scored exp-maps nor positions in metres are;
    #: on such data it pulls even a perfect prediction away from the truth.
    unit_penalty: bool = False
    unit_penalty_weight: float = 0.1
    crf_l2: float = 1e-4            # alpha of eq. 16

    def __post_init__(self) -> None:
        """Reject settings no loss can be computed with."""
        if not 0.0 <= self.loss_lambda <= 1.0:
            raise ValueError(f'loss_lambda must lie in [0, 1] (got {self.loss_lambda})')
        if not self.huber_delta > 0:
            raise ValueError(f'huber_delta must be > 0 (got {self.huber_delta})')
        for name in ('crf_l2', 'unit_penalty_weight'):
            if not getattr(self, name) >= 0:
                raise ValueError(f'{name} must be >= 0 (got {getattr(self, name)})')

    @property
    def predicts(self) -> bool:
        """Whether the prediction branch is trained (lambda > 0)."""
        return self.loss_lambda > 0.0

    @property
    def recognises(self) -> bool:
        """Whether the recognition branch is trained (lambda < 1)."""
        return self.loss_lambda < 1.0


def prediction_loss(predicted: torch.Tensor, target: torch.Tensor, delta: float = 1.0,
                    penalty_weight: float = 0.0) -> torch.Tensor:
    """Huber loss over all coordinates, plus the optional unit-norm penalty."""
    loss = F.smooth_l1_loss(predicted, target, beta=delta)
    if penalty_weight:
        squared_norm = predicted.pow(2).sum(dim=-1)
        loss = loss + penalty_weight * (squared_norm - 1.0).pow(2).mean()
    return loss


def recognition_loss(crf: LinearChainCRF, emissions: torch.Tensor, labels: torch.Tensor,
                     l2_weight: float) -> torch.Tensor:
    """CRF negative log-likelihood + alpha/2 ||omega||^2."""
    return crf.negative_log_likelihood(emissions, labels) + 0.5 * l2_weight * crf.l2_penalty()


@dataclass
class LossTerms:
    """The combined loss and its parts (parts are None when their branch is off)."""

    total: torch.Tensor
    prediction: torch.Tensor | None
    recognition: torch.Tensor | None


def combine_losses(config: LossConfig, prediction: torch.Tensor | None,
                   recognition: torch.Tensor | None) -> LossTerms:
    """L = lambda L_pred + (1 - lambda) L_rec, skipping a branch whose weight is 0."""
    lam = config.loss_lambda
    total = None
    if lam > 0.0:
        if prediction is None:
            raise ValueError('loss_lambda > 0 needs the prediction loss')
        total = lam * prediction
    if lam < 1.0:
        if recognition is None:
            raise ValueError('loss_lambda < 1 needs the recognition loss')
        part = (1.0 - lam) * recognition
        total = part if total is None else total + part
    return LossTerms(total, prediction, recognition)
