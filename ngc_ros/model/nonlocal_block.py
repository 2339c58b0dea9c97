"""Non-local GCN module (eqs. 4-10): attention over frames from encoder states.

Q = f_TC(f_RG(H)), K = f_TC(f_RG(H)) (two channels with their own weights),
V = f_RG(O), P = softmax(Q K^T / Z) V, with Z = sqrt(N * 3) when scaled.
"""
from __future__ import annotations

import math

import torch
from torch import nn

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.graph import ResGCN
from ngc_ros.model.temporal import TemporalConv


class NonLocalGCN(nn.Module):
    """Produces the attention feature map P (B, tau, N, 3) and the attention (B, tau, tau)."""

    def __init__(self, config: NGCConfig, adjacency: torch.Tensor) -> None:
        super().__init__()
        n, d_h = config.num_joints, config.hidden_per_joint
        learnable = config.learnable_adjacency
        self.value_gcn = ResGCN(config.directions * d_h, config.value_gcn_dims, n, adjacency,
                                learnable)
        self.attend = config.nonlocal_attention
        if self.attend:
            self.query_gcn = ResGCN(d_h, config.qk_gcn_dims, n, adjacency, learnable)
            self.key_gcn = ResGCN(d_h, config.qk_gcn_dims, n, adjacency, learnable)
            self.query_tc = TemporalConv(config.tau, config.tc_channels)
            self.key_tc = TemporalConv(config.tau, config.tc_channels)
        qk_features = n * config.qk_gcn_dims[1]
        self.scale = 1.0 / math.sqrt(qk_features)   # the 1/Z of eq. 4

    def forward(self, o: torch.Tensor, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """o (B, tau, N, 2 D_h), h (B, tau, N, D_h) -> (P (B, tau, N, 3), attention)."""
        b, t = h.shape[:2]
        if not self.attend:
            eye = torch.eye(t, device=h.device, dtype=h.dtype).expand(b, t, t)
            return self.value_gcn(o), eye
        q = self.query_tc(self.query_gcn(h).reshape(b, t, -1))
        k = self.key_tc(self.key_gcn(h).reshape(b, t, -1))
        v = self.value_gcn(o)
        attention = torch.softmax(q @ k.transpose(1, 2) * self.scale, dim=-1)
        p = attention @ v.reshape(b, t, -1)
        return p.reshape(v.shape), attention
