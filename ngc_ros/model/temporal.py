"""Temporal convolutions that treat the tau frames as channels (kernel 1x1).

The paper's TC converts the temporal dimension tau -> 64 -> tau; with a 1x1
kernel each feature position is mixed across time by the same weights.
"""
from __future__ import annotations

import torch
from torch import nn


class TemporalConv(nn.Module):
    """f_TC of eq. (7): ReLU(Conv(ReLU(Conv(x)))) over the time axis, tau -> C -> tau."""

    def __init__(self, tau: int, channels: int) -> None:
        super().__init__()
        self.expand = nn.Conv1d(tau, channels, kernel_size=1)
        self.contract = nn.Conv1d(channels, tau, kernel_size=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, tau, F) -> (B, tau, F)."""
        return torch.relu(self.contract(torch.relu(self.expand(x))))


class TemporalSemantics(nn.Module):
    """Res-CNN over the frame-index sequence (the action decoder's augmentation).

    The index map M[t, :] = t / (tau - 1) goes through tau -> C -> tau 1x1
    convolutions with a residual connection; the result is added to P.
    """

    def __init__(self, tau: int, channels: int, features: int) -> None:
        super().__init__()
        index = torch.linspace(0.0, 1.0, tau)[:, None].expand(tau, features)
        self.register_buffer('index_map', index.clone())
        self.expand = nn.Conv1d(tau, channels, kernel_size=1)
        self.contract = nn.Conv1d(channels, tau, kernel_size=1)

    def forward(self, batch_size: int) -> torch.Tensor:
        """The semantic feature map, (B, tau, F)."""
        m = self.index_map.unsqueeze(0)
        s = m + self.contract(torch.relu(self.expand(m)))
        return s.expand(batch_size, -1, -1)
