"""Residual GRU sequence-to-sequence motion predictor (Martinez et al., CVPR 2017).

The classic deep baseline NGC is compared with: an encoder GRU reads the observed
frames but the last, a decoder GRU cell starts from its state and the last observed
frame and, at every step, adds a decoded residual to its input pose,
pose_k = pose_(k-1) + s FC(GRU(pose_(k-1), h)), feeding its own prediction back in.
Training runs that same loop (the paper's "sampling-based loss"), so there is no teacher
forcing. The residual layer starts at zero (the model starts as zero velocity) and s
keeps its outputs O(1). Unlike "Res-sup" no action one-hot goes in: at inference the
node does not know the action, and NGC does not get it either.

Weights travel in a small safe file (tensors and JSON only, read with
``weights_only=True``) that also carries the normalisation and how they were trained.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

FORMAT = 'ngc_ros.seq2seq/1'


@dataclass(frozen=True)
class Seq2SeqMeta:
    """Shape, normalisation and provenance of one trained baseline."""

    pose_size: int
    tau: int
    horizon: int
    hidden: int = 800
    #: The decoded residual is multiplied by this (the typical normalised per-frame
    #: displacement), so that the layer's outputs are O(1); 1 = Martinez et al. exactly.
    residual_scale: float = 1.0
    #: Per-coordinate mean and std (length 3) the inputs are normalised with.
    norm_mean: tuple[float, ...] = (0.0, 0.0, 0.0)
    norm_std: tuple[float, ...] = (1.0, 1.0, 1.0)
    training: dict[str, Any] = field(default_factory=dict)


class ResidualSeq2Seq(nn.Module):
    """Normalised windows (B, tau, D) -> future frames (B, horizon, D)."""

    def __init__(self, meta: Seq2SeqMeta) -> None:
        super().__init__()
        self.meta = meta
        self.encoder = nn.GRU(meta.pose_size, meta.hidden, batch_first=True)
        self.decoder = nn.GRUCell(meta.pose_size, meta.hidden)
        self.residual = nn.Linear(meta.hidden, meta.pose_size)
        # Start as the zero-velocity predictor: training only has to learn the motion.
        nn.init.zeros_(self.residual.weight)
        nn.init.zeros_(self.residual.bias)

    def forward(self, observed: torch.Tensor) -> torch.Tensor:
        """Encode frames 0..tau-2, then decode ``horizon`` residual steps from frame tau-1."""
        _, h = self.encoder(observed[:, :-1])
        h, pose = h[0], observed[:, -1]
        poses = []
        for _ in range(self.meta.horizon):
            h = self.decoder(pose, h)
            pose = pose + self.meta.residual_scale * self.residual(h)
            poses.append(pose)
        return torch.stack(poses, dim=1)


class Seq2SeqPredictor:
    """Numpy joints in metres (S, tau, N, 3) -> (S, horizon, N, 3), normalising on the way."""

    def __init__(self, model: ResidualSeq2Seq) -> None:
        self.model = model.eval()
        self._mean = torch.tensor(model.meta.norm_mean, dtype=torch.float32)
        self._std = torch.tensor(model.meta.norm_std, dtype=torch.float32)

    @torch.inference_mode()
    def predict(self, observed: np.ndarray) -> np.ndarray:
        """Future joints for a batch of windows."""
        x = (torch.as_tensor(observed, dtype=torch.float32) - self._mean) / self._std
        s, t, n, _ = x.shape
        future = self.model(x.reshape(s, t, n * 3)).reshape(s, -1, n, 3)
        return (future * self._std + self._mean).double().numpy()


def save_seq2seq(path: str | Path, model: ResidualSeq2Seq) -> Path:
    """Write weights and metadata (atomically: a partial file never replaces a good one)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in model.state_dict().items()}
    tmp = path.with_suffix(path.suffix + '.tmp')
    torch.save({'format': FORMAT, 'meta': json.dumps(asdict(model.meta), sort_keys=True),
                'state_dict': state}, tmp)
    tmp.replace(path)
    return path


def load_seq2seq(path: str | Path) -> ResidualSeq2Seq:
    """Read a file written by :func:`save_seq2seq` without running pickled code (eval mode)."""
    blob = torch.load(Path(path), map_location='cpu', weights_only=True)
    if not isinstance(blob, dict) or blob.get('format') != FORMAT:
        raise ValueError(f'{path}: not a {FORMAT} file')
    data = json.loads(blob['meta'])
    for key in ('norm_mean', 'norm_std'):
        data[key] = tuple(data[key])
    model = ResidualSeq2Seq(Seq2SeqMeta(**data))
    model.load_state_dict(blob['state_dict'])
    return model.eval()
