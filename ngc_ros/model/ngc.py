"""The jointly trained NGC network: encoder, non-local GCN, two task decoders."""
from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from ngc_ros.model.action_decoder import ActionDecoder
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.encoder import GCNLSTMEncoder
from ngc_ros.model.graph import normalized_adjacency
from ngc_ros.model.losses import (
    LossConfig,
    LossTerms,
    combine_losses,
    prediction_loss,
    recognition_loss,
)
from ngc_ros.model.motion_decoder import MotionDecoder
from ngc_ros.model.nonlocal_block import NonLocalGCN


@dataclass
class NGCOutput:
    """One forward pass: future poses, CRF emissions and the frame attention."""

    future: torch.Tensor | None       # (B, H, N, 3)
    emissions: torch.Tensor | None    # (B, tau, C)
    attention: torch.Tensor           # (B, tau, tau)


class NGCNet(nn.Module):
    """X_prev (B, tau, N, 3) -> future motion and per-frame action emissions."""

    def __init__(self, config: NGCConfig) -> None:
        super().__init__()
        self.config = config
        adjacency = normalized_adjacency(config.num_joints, config.edges,
                                         fully_connected=config.adjacency == 'full')
        self.encoder = GCNLSTMEncoder(config, adjacency)
        self.nonlocal_gcn = NonLocalGCN(config, adjacency)
        self.motion_decoder = MotionDecoder(config)
        self.action_decoder = ActionDecoder(config)

    def forward(self, observed: torch.Tensor, future: torch.Tensor | None = None,
                teacher_forcing: float = 0.0, predict_motion: bool = True,
                recognise: bool = True) -> NGCOutput:
        """Run the shared trunk and the requested branches."""
        c = self.config
        if observed.dim() != 4 or observed.shape[1:] != (c.tau, c.num_joints, 3):
            raise ValueError(f'observed must be (B, {c.tau}, {c.num_joints}, 3), '
                             f'got {tuple(observed.shape)}')
        o, h = self.encoder(observed)
        p, attention = self.nonlocal_gcn(o, h)
        motion = (self.motion_decoder(p, observed, c.horizon, future, teacher_forcing)
                  if predict_motion else None)
        emissions = self.action_decoder(p) if recognise else None
        return NGCOutput(motion, emissions, attention)

    def loss(self, observed: torch.Tensor, future: torch.Tensor, labels: torch.Tensor,
             settings: LossConfig, teacher_forcing: float = 0.0) -> LossTerms:
        """The combined training loss (eq. 18) for one batch, with the recipe's settings.

        ``labels`` are per observed frame, (B, tau) class indices.
        """
        out = self(observed, future, teacher_forcing,
                   predict_motion=settings.predicts, recognise=settings.recognises)
        pred = None
        if out.future is not None:
            weight = settings.unit_penalty_weight if settings.unit_penalty else 0.0
            pred = prediction_loss(out.future, future, settings.huber_delta, weight)
        rec = None
        if out.emissions is not None:
            rec = recognition_loss(self.action_decoder.crf, out.emissions, labels,
                                   settings.crf_l2)
        return combine_losses(settings, pred, rec)
