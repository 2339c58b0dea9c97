"""LSTM motion decoder with residual displacements and scheduled sampling (eqs. 12-14).

The NGC map P initialises the decoder state (the "context"); each step feeds
the previous displacement together with Delta P = P_tau - P_(tau-1) and adds
the decoded displacement to the previous pose:
dx_(k) = dx_(k-1) + s FC(LSTM([dx_(k-1) / s, Delta P])), x_(k) = x_(k-1) + dx_(k),
with x_0 the last observed frame, s the config's displacement_scale (1 = the
plain equations) and the dx_(k-1) term the LSTM layer's residual connection
(``velocity_residual``; without it dx_(k) is the FC output alone, eq. 14 read
literally).
The residual is taken on poses rather than on P because P is a non-negative
attention feature (ReLU outputs), not a pose.
With ``linear_skip`` each decoded frame also gets a learned linear filter of the
observed window, x_(k) += sum_t W[k, t] (x_t - x_tau) (:func:`linear_skip`): the
decoder then models what such a filter misses.
"""
from __future__ import annotations

import torch
from torch import nn

from ngc_ros.model.config import NGCConfig


def teacher_forcing_probability(epoch: int, decay: float = 0.995, start: float = 1.0) -> float:
    """p = start * decay^epoch: the chance of feeding the ground truth at a step."""
    if epoch < 0:
        raise ValueError(f'epoch must be >= 0 (got {epoch})')
    return start * decay ** epoch


class MotionDecoder(nn.Module):
    """Predicts `horizon` future frames (B, H, N, 3) from P and the observed window."""

    def __init__(self, config: NGCConfig) -> None:
        super().__init__()
        n3 = config.pose_size
        hidden = config.num_joints * config.decoder_hidden_per_joint
        self.hidden = hidden
        self.scale = config.displacement_scale
        self.velocity_residual = config.velocity_residual
        self.context = nn.Linear(config.tau * n3, 2 * hidden)
        self.cell = nn.LSTMCell(2 * n3, hidden)
        self.output = nn.Linear(hidden, n3)
        self.skip = (nn.Parameter(torch.zeros(config.horizon, config.tau))
                     if config.linear_skip else None)

    def forward(self, p: torch.Tensor, observed: torch.Tensor, horizon: int,
                future: torch.Tensor | None = None,
                teacher_forcing: float = 0.0) -> torch.Tensor:
        """Roll the decoder out.

        ``future`` (B, H, N, 3) enables teacher forcing: at each step after the
        first, each sample feeds the ground truth with probability
        ``teacher_forcing`` (a coin flip per sample and step), else its own
        prediction.
        """
        b, t, n, _ = observed.shape
        state = torch.tanh(self.context(p.reshape(b, -1)))
        h, c = state.split(self.hidden, dim=-1)
        c = c.contiguous()
        delta_p = (p[:, -1] - p[:, -2]).reshape(b, -1)
        pose = observed[:, -1].reshape(b, -1)
        displacement = pose - observed[:, -2].reshape(b, -1)
        use_truth = future is not None and teacher_forcing > 0.0
        if use_truth:
            truth = future.reshape(b, horizon, -1)
            coins = torch.rand(b, horizon, 1, device=observed.device) < teacher_forcing
        outputs = []
        for k in range(horizon):
            if use_truth and k > 0:
                true_pose = truth[:, k - 1]
                true_prev = truth[:, k - 2] if k > 1 else observed[:, -1].reshape(b, -1)
                pose = torch.where(coins[:, k], true_pose, pose)
                displacement = torch.where(coins[:, k], true_pose - true_prev, displacement)
            h, c = self.cell(torch.cat((displacement / self.scale, delta_p), dim=-1), (h, c))
            change = self.output(h) * self.scale
            displacement = displacement + change if self.velocity_residual else change
            pose = pose + displacement
            outputs.append(pose)
        future = torch.stack(outputs, dim=1).reshape(b, horizon, n, 3)
        if self.skip is None:
            return future
        return future + linear_skip(self.skip, observed)


def linear_skip(weights: torch.Tensor, observed: torch.Tensor) -> torch.Tensor:
    """sum_t W[k, t] (x_t - x_tau): (H, tau) weights, (B, tau, N, 3) -> (B, H, N, 3)."""
    return torch.einsum('kt,btnc->bknc', weights, observed - observed[:, -1:])
