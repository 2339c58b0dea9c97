"""LSTM motion decoder with residual poses and scheduled sampling (eqs. 12-14).

The NGC map P initialises the decoder state (the "context"); each step feeds
the previous displacement together with Delta P = P_tau - P_(tau-1) and adds
the decoded displacement to the previous pose (eq. 14 read literally):
dx_(k) = s FC(LSTM([dx_(k-1) / s, Delta P])), x_(k) = x_(k-1) + dx_(k),
with x_0 the last observed frame and s the config's displacement_scale (1 = the
plain equations).
The residual is taken on poses rather than on P because P is a non-negative
attention feature (ReLU outputs), not a pose.
With ``linear_skip`` each decoded frame also gets a learned linear filter of the
observed window, x_(k) += sum_t W[k, t] (x_t - x_tau) (:func:`linear_skip`): the
decoder then models what such a filter misses. With ``baseline_gate`` the decoder's
frames are mixed per window and step with the window mean and constant velocity (and,
with ``linear_skip``, x_tau + the filter as a fourth prediction instead of the sum;
with ``acceleration_expert``, constant acceleration as the last; :func:`gated_baselines`).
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
        self.context = nn.Linear(config.tau * n3, 2 * hidden)
        self.cell = nn.LSTMCell(2 * n3, hidden)
        self.output = nn.Linear(hidden, n3)
        self.skip = (nn.Parameter(torch.zeros(config.horizon, config.tau))
                     if config.linear_skip else None)
        # Per step: logits = gate @ [log E1, log E2] + bias over (decoder, mean, constant
        # velocity[, linear filter][, constant acceleration]); zero gates start every
        # window at the same mixture.
        self.acceleration = config.acceleration_expert
        experts = 3 + int(config.linear_skip) + int(config.acceleration_expert)
        self.gate = (nn.Parameter(torch.zeros(config.horizon, experts, 2))
                     if config.baseline_gate else None)
        self.gate_bias = (nn.Parameter(torch.zeros(config.horizon, experts))
                          if config.baseline_gate else None)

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
            displacement = self.output(h) * self.scale
            pose = pose + displacement
            outputs.append(pose)
        future = torch.stack(outputs, dim=1).reshape(b, horizon, n, 3)
        if self.gate is not None:
            return gated_baselines(future, observed, self.gate, self.gate_bias, self.scale,
                                   self.skip, self.acceleration)
        if self.skip is not None:
            future = future + linear_skip(self.skip, observed)
        return future


def linear_skip(weights: torch.Tensor, observed: torch.Tensor) -> torch.Tensor:
    """sum_t W[k, t] (x_t - x_tau): (H, tau) weights, (B, tau, N, 3) -> (B, H, N, 3)."""
    return torch.einsum('kt,btnc->bknc', weights, observed - observed[:, -1:])


#: Added to the mean squares before the log: far below any tracker's noise (normalised units).
GATE_EPS = 1e-8
#: The gate's logits are GATE_GAIN (G f + b): under Adam a parameter moves ~lr per step,
#: and a switch between the predictions needs logit gaps of ~5, which at gain 1
#: took 5 epochs, while the decoder had begun to overfit.
GATE_GAIN = 10.0


def motion_statistics(observed: torch.Tensor, scale: float = 1.0) -> torch.Tensor:
    """[log mean dx^2, log mean d2x^2] / scale^2 of each window (B, tau, N, 3) -> (B, 2).

    Smooth motion has large first and small second differences; a still pose under
    white noise has second differences three times the first (6 sigma^2 vs 2 sigma^2).
    Divided by the typical displacement ``scale`` the statistics sit near 0 for
    typical motion, so that a gate of O(1) weights can tell still from moving.
    """
    first = (observed[:, 1:] - observed[:, :-1]) / scale
    second = first[:, 1:] - first[:, :-1]
    return torch.stack((torch.log(first.square().mean(dim=(1, 2, 3)) + GATE_EPS),
                        torch.log(second.square().mean(dim=(1, 2, 3)) + GATE_EPS)), dim=-1)


def gated_baselines(future: torch.Tensor, observed: torch.Tensor, gate: torch.Tensor,
                    bias: torch.Tensor, scale: float = 1.0,
                    linear: torch.Tensor | None = None, acceleration: bool = False
                    ) -> torch.Tensor:
    """w0 future_k + w1 mean(X) + w2 (x_tau + k v) [+ w3 (x_tau + L_k)] [+ wE-1 (x_tau + k v
    + k(k+1)/2 a)], w = softmax(g (G f + b)).

    ``future`` (B, H, N, 3), ``observed`` (B, tau, N, 3), ``gate`` (H, E, 2), ``bias``
    (H, E); f = :func:`motion_statistics` at ``scale``, v = x_tau - x_(tau-1), k
    counts from 1 and g = :data:`GATE_GAIN`. With ``linear`` (H, tau) weights a fourth
    prediction is the learned linear filter of the window, L_k = :func:`linear_skip`;
    with ``acceleration`` the last is constant acceleration, a = x_tau - 2 x_(tau-1) +
    x_(tau-2) (the frame k steps on from x_tau under a constant second difference).
    """
    horizon = future.shape[1]
    stats = motion_statistics(observed, scale)
    logits = GATE_GAIN * (torch.einsum('kef,bf->bke', gate, stats) + bias)
    weights = torch.softmax(logits, dim=-1)[..., None, None]          # (B, H, E, 1, 1)
    last = observed[:, -1:]
    steps = torch.arange(1, horizon + 1, dtype=future.dtype, device=future.device)
    constant_velocity = last + steps[None, :, None, None] * (last - observed[:, -2:-1])
    held = observed.mean(dim=1, keepdim=True)
    mixed = (weights[:, :, 0] * future + weights[:, :, 1] * held
             + weights[:, :, 2] * constant_velocity)
    if linear is not None:
        mixed = mixed + weights[:, :, 3] * (last + linear_skip(linear, observed))
    if acceleration:
        accel = last - 2 * observed[:, -2:-1] + observed[:, -3:-2]
        ramp = (steps * (steps + 1) / 2)[None, :, None, None]
        mixed = mixed + weights[:, :, -1] * (constant_velocity + ramp * accel)
    return mixed
