"""Graph convolution over the skeleton: the normalised adjacency and GCN layers.

Eq. (5)/(6): g(X) = ReLU(BN(D^-1/2 (A + I) D^-1/2 X W)), applied per frame to
node features X of shape (..., N, F_in).
"""
from __future__ import annotations

import torch
from torch import nn


def normalized_adjacency(num_joints: int, edges: tuple[tuple[int, int], ...] | list,
                         fully_connected: bool = False) -> torch.Tensor:
    """D^-1/2 (A + I) D^-1/2 for a skeleton (or a fully connected graph).

    A is symmetric: each (child, parent) edge links both ways. With
    ``fully_connected`` every pair of joints is linked, as in the paper's NGC.
    """
    if fully_connected:
        a = torch.ones(num_joints, num_joints, dtype=torch.float64)
    else:
        a = torch.zeros(num_joints, num_joints, dtype=torch.float64)
        for child, parent in edges:
            if child != parent:
                a[child, parent] = 1.0
                a[parent, child] = 1.0
        a = a + torch.eye(num_joints, dtype=torch.float64)
    a = a.clamp(max=1.0)
    inv_sqrt_degree = a.sum(dim=1).rsqrt()
    return (inv_sqrt_degree[:, None] * a * inv_sqrt_degree[None, :]).float()


class GraphConv(nn.Module):
    """One GCN layer: Â X W (+ b), with Â fixed or learnable.

    Input (..., N, F_in) -> output (..., N, F_out).
    """

    def __init__(self, in_features: int, out_features: int, adjacency: torch.Tensor,
                 learnable: bool = False) -> None:
        super().__init__()
        self.weight = nn.Parameter(torch.empty(in_features, out_features))
        self.bias = nn.Parameter(torch.zeros(out_features))
        nn.init.xavier_uniform_(self.weight)
        if learnable:
            self.adjacency = nn.Parameter(adjacency.clone())
        else:
            self.register_buffer('adjacency', adjacency.clone())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Â X W + b over the joint axis (second to last)."""
        return torch.matmul(self.adjacency, x @ self.weight) + self.bias


class GCNBlock(nn.Module):
    """GCN layer followed by batch normalisation and ReLU (one line of eq. 5/6).

    Batch norm is over the N x F_out features, with batch and time as samples.
    """

    def __init__(self, in_features: int, out_features: int, num_joints: int,
                 adjacency: torch.Tensor, learnable: bool = False) -> None:
        super().__init__()
        self.gcn = GraphConv(in_features, out_features, adjacency, learnable)
        self.norm = nn.BatchNorm1d(num_joints * out_features)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, T, N, F_in) -> (B, T, N, F_out)."""
        y = self.gcn(x)
        b, t, n, f = y.shape
        y = self.norm(y.reshape(b * t, n * f)).reshape(b, t, n, f)
        return torch.relu(y)


class ResGCN(nn.Module):
    """f_RG of eq. (6): two GCN+BN+ReLU blocks, F_in -> F_mid -> F_out per joint."""

    def __init__(self, in_features: int, dims: tuple[int, int], num_joints: int,
                 adjacency: torch.Tensor, learnable: bool = False) -> None:
        super().__init__()
        mid, out = dims
        self.first = GCNBlock(in_features, mid, num_joints, adjacency, learnable)
        self.second = GCNBlock(mid, out, num_joints, adjacency, learnable)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, T, N, F_in) -> (B, T, N, F_out)."""
        return self.second(self.first(x))
