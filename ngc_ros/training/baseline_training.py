"""Train the residual GRU seq2seq baseline once, reproducibly, and cache its weights.

A fixed seed and a fixed number of Adam steps (not a time budget) make the result a
function of the data and the settings alone, so the cache file is named after both
and a second bench run reuses it. Inputs are normalised per coordinate with the
training windows' statistics, as NGC's are; the loss is the mean squared error of the
normalised future (Martinez et al.), computed on the model's own roll-out.
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import torch
from torch import nn
from torch.utils.data import DataLoader

from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.data.windows import WindowSet
from ngc_ros.model.seq2seq_baseline import (
    ResidualSeq2Seq,
    Seq2SeqMeta,
    load_seq2seq,
    save_seq2seq,
)
from ngc_ros.training.window_dataset import WindowDataset, displacement_scale, window_stats


@dataclass(frozen=True)
class BaselineSettings:
    """How the baseline is trained (part of the cache key)."""

    steps: int = 300
    batch_size: int = 32
    learning_rate: float = 2e-3
    grad_clip: float = 5.0
    hidden: int = 800
    seed: int = 0
    threads: int = 2


def cache_file(cache_dir: Path, settings: BaselineSettings, data_description: str,
               windows: WindowSet) -> Path:
    """The weights file for these settings and this training data."""
    key = json.dumps({'settings': asdict(settings), 'data': data_description,
                      'shape': [list(windows.observed.shape), list(windows.future.shape)]},
                     sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:12]
    return Path(cache_dir) / f'seq2seq_gru{settings.hidden}_{digest}.pt'


def train_seq2seq(train: WindowSet, settings: BaselineSettings,
                  data_description: str) -> ResidualSeq2Seq:
    """Train from scratch on ``train`` (body-frame windows in metres) and return it (eval)."""
    s, tau, n, _ = train.observed.shape
    horizon = train.future.shape[1]
    stats = window_stats(train)
    torch.manual_seed(settings.seed)
    meta = Seq2SeqMeta(pose_size=n * 3, tau=tau, horizon=horizon, hidden=settings.hidden,
                       residual_scale=displacement_scale(train, stats),
                       norm_mean=tuple(stats.mean.tolist()), norm_std=tuple(stats.std.tolist()))
    model = ResidualSeq2Seq(meta).train()
    batches = DataLoader(WindowDataset(train, stats), batch_size=settings.batch_size,
                         shuffle=True, drop_last=True,
                         generator=torch.Generator().manual_seed(settings.seed))
    optimizer = torch.optim.Adam(model.parameters(), lr=settings.learning_rate)
    step, start, loss = 0, time.perf_counter(), torch.tensor(float('nan'))
    with compute_threads(settings.threads):
        while step < settings.steps:
            for observed, future, _ in batches:
                b = len(observed)
                loss = nn.functional.mse_loss(model(observed.reshape(b, tau, -1)),
                                              future.reshape(b, horizon, -1))
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                nn.utils.clip_grad_norm_(model.parameters(), settings.grad_clip)
                optimizer.step()
                step += 1
                if step % 100 == 0:
                    print(f'seq2seq baseline: step {step}/{settings.steps}, '
                          f'loss {loss.item():.4f}', file=sys.stderr)
                if step == settings.steps:
                    break
    model.meta = replace(meta, training={
        **asdict(settings), 'data': data_description, 'windows': s,
        'final_loss': loss.item(), 'seconds': round(time.perf_counter() - start, 1)})
    return model.eval()


def cached_seq2seq(cache_dir: Path, train: WindowSet, settings: BaselineSettings,
                   data_description: str) -> tuple[ResidualSeq2Seq, bool]:
    """(model, whether it came from the cache): train and save it on the first call."""
    path = cache_file(cache_dir, settings, data_description, train)
    if path.is_file():
        return load_seq2seq(path), True
    model = train_seq2seq(train, settings, data_description)
    save_seq2seq(path, model)
    return model, False
