"""Linear-chain conditional random field (eq. 11) over per-frame action emissions.

p(y | x) = exp(score(x, y)) / Z(x), with
score = start[y_1] + sum_t emissions[t, y_t] + sum_t transitions[y_(t-1), y_t].
The forward algorithm gives log Z (for the negative log-likelihood), Viterbi
the most probable label path, and the last forward vector the marginal of the
newest frame.
"""
from __future__ import annotations

import torch
from torch import nn


class LinearChainCRF(nn.Module):
    """CRF with a learnt transition matrix (from, to) and start scores."""

    def __init__(self, num_classes: int) -> None:
        super().__init__()
        self.num_classes = num_classes
        self.transitions = nn.Parameter(torch.zeros(num_classes, num_classes))
        self.start = nn.Parameter(torch.zeros(num_classes))

    def _check(self, emissions: torch.Tensor) -> None:
        if emissions.dim() != 3 or emissions.shape[-1] != self.num_classes:
            raise ValueError(f'emissions must be (B, T, {self.num_classes}), '
                             f'got {tuple(emissions.shape)}')

    def path_score(self, emissions: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
        """Unnormalised log score of given label paths: (B, T, C), (B, T) -> (B,)."""
        self._check(emissions)
        emitted = emissions.gather(-1, labels.unsqueeze(-1)).squeeze(-1).sum(dim=1)
        moved = self.transitions[labels[:, :-1], labels[:, 1:]].sum(dim=1)
        return self.start[labels[:, 0]] + emitted + moved

    def forward_scores(self, emissions: torch.Tensor) -> torch.Tensor:
        """Forward vectors alpha (B, T, C): log-sum of all paths ending in each class."""
        self._check(emissions)
        alpha = self.start + emissions[:, 0]
        alphas = [alpha]
        for t in range(1, emissions.shape[1]):
            alpha = torch.logsumexp(alpha.unsqueeze(2) + self.transitions, dim=1) + emissions[:, t]
            alphas.append(alpha)
        return torch.stack(alphas, dim=1)

    def log_partition(self, emissions: torch.Tensor) -> torch.Tensor:
        """log Z(x) by the forward algorithm, (B,)."""
        return torch.logsumexp(self.forward_scores(emissions)[:, -1], dim=-1)

    def negative_log_likelihood(self, emissions: torch.Tensor,
                                labels: torch.Tensor) -> torch.Tensor:
        """Mean over the batch of (log Z - score(y)) / T: per frame, as eq. 17 averages.

        The sum over a window's T frames would grow with tau and make lambda of
        eq. 18 mean something else for every window length.
        """
        sequence_nll = self.log_partition(emissions) - self.path_score(emissions, labels)
        return sequence_nll.mean() / emissions.shape[1]

    def last_frame_marginals(self, emissions: torch.Tensor) -> torch.Tensor:
        """p(y_T = c | x), (B, C): the newest frame's class probabilities."""
        return torch.softmax(self.forward_scores(emissions)[:, -1], dim=-1)

    def viterbi(self, emissions: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Most probable label path (B, T) and its score (B,)."""
        self._check(emissions)
        score = self.start + emissions[:, 0]
        backpointers = []
        for t in range(1, emissions.shape[1]):
            candidates = score.unsqueeze(2) + self.transitions
            score, best_prev = candidates.max(dim=1)
            score = score + emissions[:, t]
            backpointers.append(best_prev)
        best_score, last = score.max(dim=-1)
        path = [last]
        for best_prev in reversed(backpointers):
            last = best_prev.gather(1, last.unsqueeze(1)).squeeze(1)
            path.append(last)
        return torch.stack(path[::-1], dim=1), best_score

    def l2_penalty(self) -> torch.Tensor:
        """||omega||^2 over the CRF's own parameters (the alpha/2 term of eq. 16)."""
        return self.transitions.pow(2).sum() + self.start.pow(2).sum()
