"""GCN-LSTM encoder (eqs. 1-3): FC embedding, one GCN layer, a 4-layer Bi-LSTM."""
from __future__ import annotations

import torch
from torch import nn

from ngc_ros.model.config import NGCConfig
from ngc_ros.model.graph import GraphConv


class GCNLSTMEncoder(nn.Module):
    """E = f_em(X), G = f_GCN(E), (O, H) = f_BiLSTM(G).

    Returns O (B, tau, N, 2 D_h), the concatenated forward/backward outputs of
    the last layer, and H (B, tau, N, D_h), the per-step hidden states of the
    last layer averaged over the two directions (the paper's H has D_h
    features per joint, O has 2 D_h). Without ``bidirectional`` both are the
    forward outputs (D_h per joint).
    """

    def __init__(self, config: NGCConfig, adjacency: torch.Tensor) -> None:
        super().__init__()
        self.config = config
        n3 = config.pose_size
        self.embedding = nn.Linear(n3, n3)
        self.gcn = GraphConv(3, 3, adjacency, learnable=config.learnable_adjacency)
        self.lstm = nn.LSTM(n3, config.encoder_hidden, num_layers=config.lstm_layers,
                            batch_first=True, bidirectional=config.bidirectional)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """x (B, tau, N, 3) -> (O, H)."""
        b, t, n, _ = x.shape
        e = self.embedding(x.reshape(b, t, n * 3)).reshape(b, t, n, 3)
        g = torch.relu(self.gcn(e))
        o, _ = self.lstm(g.reshape(b, t, n * 3))
        d_h = self.config.hidden_per_joint
        if not self.config.bidirectional:
            o_joints = o.reshape(b, t, n, d_h)
            return o_joints, o_joints
        forward_h, backward_h = o.chunk(2, dim=-1)
        h = 0.5 * (forward_h + backward_h)
        # Per-joint view: joint j gets its D_h forward then its D_h backward features.
        o_joints = torch.cat((forward_h.reshape(b, t, n, d_h),
                              backward_h.reshape(b, t, n, d_h)), dim=-1)
        return o_joints, h.reshape(b, t, n, d_h)
