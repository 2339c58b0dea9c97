"""Action recognition decoder: temporal semantics, SMP, temporal convs, CRF emissions.

P* = P + S (S from the frame-index Res-CNN), a 3x3 spatial-temporal max pool
that keeps the shape, then two temporal convolution + max-pool layers
(N*3 -> N*8 -> N*16 channels) and a per-frame linear layer to class emissions
for the CRF. Time is kept throughout so the CRF labels every observed frame.
"""
from __future__ import annotations

import torch
from torch import nn

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.crf import LinearChainCRF
from ngc_ros.model.temporal import TemporalSemantics


class ActionDecoder(nn.Module):
    """P (B, tau, N, 3) -> per-frame emissions (B, tau, C); owns the CRF."""

    def __init__(self, config: NGCConfig) -> None:
        super().__init__()
        n = config.num_joints
        first, second = (n * d for d in config.action_dims_per_joint)
        k = config.action_kernel
        self.semantics = TemporalSemantics(config.tau, config.semantic_channels, config.pose_size)
        self.pool = nn.MaxPool2d(3, stride=1, padding=1)
        self.convs = nn.Sequential(
            nn.Conv1d(config.pose_size, first, k, padding=k // 2), nn.ReLU(),
            nn.MaxPool1d(3, stride=1, padding=1),
            nn.Conv1d(first, second, k, padding=k // 2), nn.ReLU(),
            nn.MaxPool1d(3, stride=1, padding=1),
        )
        self.classifier = nn.Linear(second, config.num_classes)
        self.crf = LinearChainCRF(config.num_classes)

    def forward(self, p: torch.Tensor) -> torch.Tensor:
        """Emission scores (B, tau, C)."""
        b, t, n, _ = p.shape
        augmented = p.reshape(b, t, n * 3) + self.semantics(b)
        pooled = self.pool(augmented.reshape(b, t, n, 3).permute(0, 3, 1, 2))
        features = self.convs(pooled.permute(0, 2, 3, 1).reshape(b, t, n * 3).transpose(1, 2))
        return self.classifier(features.transpose(1, 2))
