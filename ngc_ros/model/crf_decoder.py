"""Viterbi path and newest-frame marginals of a trained linear-chain CRF, in numpy.

The network's emissions come out of ONNX Runtime as numpy arrays; decoding them here
saves the round trip through torch and its ~2 tau small calls per window. The
recursions are the torch CRF's (:class:`ngc_ros.model.crf.LinearChainCRF`), not a
copy of a layer: the CRF has no forward pass of its own to export.
"""
from __future__ import annotations

import numpy as np

from ngc_ros.model.crf import LinearChainCRF


class CRFDecoder:
    """A snapshot of a CRF's potentials that decodes batches of emissions.

    The Viterbi recursion makes the torch CRF's float32 sums and first-index argmax, so
    the paths are the same, ties included; the forward recursion runs in float64 (log
    space), so the marginals are exact to float64 rounding.
    """

    def __init__(self, crf: LinearChainCRF) -> None:
        self.transitions = crf.transitions.detach().cpu().numpy().astype(np.float32)
        self.start = crf.start.detach().cpu().numpy().astype(np.float32)
        self._transitions64 = self.transitions.astype(np.float64)
        self._start64 = self.start.astype(np.float64)

    def decode(self, emissions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """emissions (B, T, C) float32 -> path (B, T) int64, marginals (B, C) float64."""
        b, t, _ = emissions.shape
        score = self.start + emissions[:, 0]
        alpha = self._start64 + emissions[:, 0]
        backpointers = []
        for i in range(1, t):
            candidates = score[:, :, None] + self.transitions
            backpointers.append(candidates.argmax(axis=1))
            score = candidates.max(axis=1) + emissions[:, i]
            alpha = np.logaddexp.reduce(alpha[:, :, None] + self._transitions64, axis=1) \
                + emissions[:, i]
        path = np.empty((b, t), np.int64)
        path[:, -1] = score.argmax(axis=-1)
        rows = np.arange(b)
        for i in range(t - 2, -1, -1):
            path[:, i] = backpointers[i][rows, path[:, i + 1]]
        weights = np.exp(alpha - alpha.max(axis=-1, keepdims=True))
        return path, weights / weights.sum(axis=-1, keepdims=True)
