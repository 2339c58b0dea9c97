"""The epoch loop: Adam, step decay, scheduled sampling, logs, checkpoints, resume.

Every epoch writes ``model.pt`` (the self-describing inference checkpoint of the
latest epoch), ``best.pt`` (the same for the best epoch so far by the run's
selection criterion, ``val_error``, eq. 18's ``val_total`` or
``val_error_near_best_accuracy``: early stopping chosen on the validation split
only), optionally ``epoch_NNN.pt`` (every epoch's checkpoint, to compare epochs
afterwards on held-out benchmarks),
``state.pt`` (optimiser, scheduler, RNG states: everything ``--resume`` needs
to continue exactly), ``log.csv`` and ``loss.png`` into the output folder.

A run may start from a checkpoint's weights and train only one submodule
(:attr:`TrainSettings.train_only`, e.g. the recognition branch): the other parameters
are frozen and their modules kept in eval mode, so their batch-norm statistics stay too.
"""
from __future__ import annotations

import csv
import json
import shutil
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn.parallel import DistributedDataParallel
from torch.utils.data import DataLoader, DistributedSampler
from tqdm import tqdm

from ngc_ros.data.windows import NormStats, WindowSet
from ngc_ros.model.checkpoint import CheckpointError, CheckpointMeta, save_checkpoint
from ngc_ros.model.losses import LossConfig
from ngc_ros.model.motion_decoder import teacher_forcing_probability
from ngc_ros.model.ngc import NGCNet
from ngc_ros.training.distributed import (
    ProcessGroup,
    average,
    init_process_group,
    pick_device,
    reduce_sum,
)
from ngc_ros.training.loss_plot import plot_losses
from ngc_ros.training.recipe import TrainingConfig
from ngc_ros.training.window_dataset import WindowDataset

STATE_FORMAT = 'ngc_ros.train_state/1'
#: The checkpoint of the best epoch by the run's selection criterion.
BEST_CHECKPOINT = 'best.pt'
#: The criterion that takes the lowest ``val_error`` among the epochs whose
#: ``val_accuracy`` is within :data:`ACCURACY_MARGIN` of the run's best. ``val_total``
#: adds lambda times the recognition loss, which rises once the classifier overfits the
#: training people while the prediction still improves: it chose the second epoch of
#: five in two of five default-model runs, each worse on held-out prediction than the
#: epoch this criterion chooses (docs/runs/default_slowed_walkers/README.md); the
#: accuracy margin keeps an epoch whose labels lag far behind from being chosen.
NEAR_BEST_ACCURACY = 'val_error_near_best_accuracy'
#: How far below the run's best validation accuracy an epoch may be and still be chosen.
ACCURACY_MARGIN = 0.01
#: How an epoch is chosen (lowest wins): the mean joint error of the predictions, eq.
#: 18's joint loss (prediction + lambda x recognition), or the error among the epochs
#: near the best accuracy.
SELECTION_CRITERIA = ('val_error', 'val_total', NEAR_BEST_ACCURACY)
#: Recipe settings a resumed run may change: only the total epoch count (extending a
#: run). The LR step size is not among them: the restored scheduler state keeps it.
RESUMABLE_CHANGES = ('epochs',)
LOG_FIELDS = ('epoch', 'lr', 'teacher_forcing', 'train_total', 'train_pred', 'train_rec',
              'val_total', 'val_pred', 'val_rec', 'val_error', 'val_accuracy', 'seconds')


@dataclass
class TrainSettings:
    """Where and how to run a training (the network is the checkpoint meta's NGCConfig,
    how it is fitted the :class:`~ngc_ros.training.recipe.TrainingConfig`)."""

    out_dir: Path
    seed: int = 0
    device: str = 'auto'
    resume: bool = False
    torch_threads: int = 0          # 0 = torch default
    storage: str = 'float32'
    progress: bool = True
    select_by: str = 'val_error'    # one of SELECTION_CRITERIA: which epoch best.pt holds
    keep_epochs: bool = False       # also write every epoch's checkpoint as epoch_NNN.pt
    #: Write best.pt (off for a refit, whose validation data trained: nothing to choose).
    keep_best: bool = True
    #: Start from these weights (a checkpoint's state dict) instead of a fresh network.
    initial_state: dict[str, torch.Tensor] | None = None
    #: Train only the submodule of this name (e.g. ``action_decoder``, the recognition
    #: branch); every other parameter and normalisation statistic stays as it started,
    #: its modules in eval mode. None: train the whole network.
    train_only: str | None = None


def check_selection(criterion: str, keep_epochs: bool = True) -> str:
    """``criterion`` if it is one of SELECTION_CRITERIA, else a ValueError saying which are;
    :data:`NEAR_BEST_ACCURACY` also needs the kept epochs (``keep_epochs``)."""
    if criterion not in SELECTION_CRITERIA:
        raise ValueError(f"select_by must be one of {', '.join(SELECTION_CRITERIA)} "
                         f'(got {criterion!r})')
    if criterion == NEAR_BEST_ACCURACY and not keep_epochs:
        raise ValueError(f'select_by {NEAR_BEST_ACCURACY} needs keep_epochs: a later epoch '
                         'of higher accuracy can make an earlier one the best, and best.pt '
                         'is then copied from its kept file')
    return criterion


def best_epoch(rows: list[dict[str, float]], criterion: str = 'val_error') -> int:
    """The 1-based epoch whose ``criterion`` column is lowest (the latest among ties); for
    :data:`NEAR_BEST_ACCURACY` the lowest ``val_error`` among the epochs whose
    ``val_accuracy`` is at most :data:`ACCURACY_MARGIN` below the best of ``rows``."""
    if check_selection(criterion) == NEAR_BEST_ACCURACY:
        top = max(row['val_accuracy'] for row in rows)
        values = {i: row['val_error'] for i, row in enumerate(rows, 1)
                  if row['val_accuracy'] >= top - ACCURACY_MARGIN}
    else:
        values = {i: row[criterion] for i, row in enumerate(rows, 1)}
    lowest = min(values.values())
    return max(i for i, v in values.items() if v <= lowest)


def epoch_checkpoint_name(epoch: int) -> str:
    """File name of one epoch's kept checkpoint (``keep_epochs``), e.g. epoch_007.pt."""
    return f'epoch_{epoch:03d}.pt'


class _LossModule(nn.Module):
    """Puts the loss inside ``forward`` so DistributedDataParallel syncs gradients."""

    def __init__(self, model: NGCNet, settings: LossConfig) -> None:
        super().__init__()
        self.model, self.settings = model, settings

    def forward(self, observed, future, labels, teacher_forcing: float):
        terms = self.model.loss(observed, future, labels, self.settings, teacher_forcing)
        return terms.total, terms.prediction, terms.recognition


def _value(t: torch.Tensor | None) -> float:
    return float('nan') if t is None else float(t.detach())


class Trainer:
    """Trains one NGCNet on window arrays; resumable and deterministic on CPU.

    ``meta`` describes the network (its checkpoints' metadata, which gain the recipe as
    ``training['recipe']``), ``recipe`` how it is fitted, ``settings`` where and how the
    run goes.
    """

    def __init__(self, meta: CheckpointMeta, recipe: TrainingConfig, train: WindowSet,
                 val: WindowSet, settings: TrainSettings) -> None:
        self.meta = with_training_record(meta, recipe=recipe.to_dict())
        self.recipe, self.settings = recipe, settings
        # Before any epoch, not after the first (no best.pt: nothing to copy from).
        check_selection(settings.select_by, settings.keep_epochs or not settings.keep_best)
        self.out = Path(settings.out_dir)
        self.group: ProcessGroup = init_process_group(settings.device)
        self.device = pick_device(settings.device, self.group)
        if settings.torch_threads:
            torch.set_num_threads(settings.torch_threads)
        torch.manual_seed(settings.seed + self.group.rank)
        config = meta.config
        shape = (-1, 3) if len(meta.norm_mean) == config.pose_size else (3,)
        stats = NormStats(np.reshape(meta.norm_mean, shape), np.reshape(meta.norm_std, shape))
        self.std = torch.as_tensor(stats.std, dtype=torch.float32, device=self.device)
        #: Triples val_error averages: exp-map benchmarks zero the root position and
        #: rotation (triples 0 and 1) before scoring, so validation leaves them out too.
        self.scored = slice(2, None) if meta.representation == 'expmap' else slice(None)
        self.train_set = WindowDataset(train, stats)
        self.val_set = WindowDataset(val, stats)
        self.model = NGCNet(config).to(self.device)
        if settings.initial_state is not None:
            self.model.load_state_dict(settings.initial_state)
        elif recipe.zero_velocity_start:
            nn.init.zeros_(self.model.motion_decoder.output.weight)
            nn.init.zeros_(self.model.motion_decoder.output.bias)
        self.trained = (self.model if settings.train_only is None
                        else self.model.get_submodule(settings.train_only))
        for parameter in self.model.parameters():
            parameter.requires_grad_(False)
        for parameter in self.trained.parameters():
            parameter.requires_grad_(True)
        self.optimizer = torch.optim.Adam(self.trained.parameters(), lr=recipe.learning_rate)
        self.scheduler = torch.optim.lr_scheduler.StepLR(
            self.optimizer, step_size=recipe.lr_step_epochs, gamma=recipe.lr_decay)
        self.shuffle = torch.Generator().manual_seed(settings.seed)
        self.loss_module: nn.Module = _LossModule(self.model, recipe.loss)
        if self.group.distributed:
            unused = not (recipe.loss.predicts and recipe.loss.recognises)
            self.loss_module = DistributedDataParallel(
                self.loss_module, find_unused_parameters=unused,
                device_ids=[self.device.index] if self.device.type == 'cuda' else None)
        self.epoch = 0
        self.rows: list[dict[str, float]] = []
        if settings.resume:
            self._load_state()

    # -- state ---------------------------------------------------------------

    def _state_path(self) -> Path:
        return self.out / 'state.pt'

    def _save(self) -> None:
        if not self.group.is_main:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        state = {'format': STATE_FORMAT, 'epoch': self.epoch,
                 'model': self.model.state_dict(), 'optimizer': self.optimizer.state_dict(),
                 'scheduler': self.scheduler.state_dict(), 'torch_rng': torch.get_rng_state(),
                 'shuffle_rng': self.shuffle.get_state(), 'log': json.dumps(self.rows),
                 'meta': self.meta.to_json()}
        tmp = self._state_path().with_suffix('.tmp')
        torch.save(state, tmp)
        tmp.replace(self._state_path())
        # save_checkpoint copies each tensor to the CPU: the live model stays where it is.
        save_checkpoint(self.out / 'model.pt', self.model, self.meta,
                        self.settings.storage)
        if self.settings.keep_epochs:
            save_checkpoint(self.out / epoch_checkpoint_name(self.epoch), self.model,
                            self.meta, self.settings.storage)
        if self.settings.keep_best and self.rows:
            self._keep_best()
        self._write_log()

    def _keep_best(self) -> None:
        """Make best.pt the best epoch's checkpoint: this epoch's weights when it is the
        best, else (only :data:`NEAR_BEST_ACCURACY` moves back) the kept file of the
        earlier epoch that became the best."""
        best = best_epoch(self.rows, self.settings.select_by)
        held = best_epoch(self.rows[:-1], self.settings.select_by) if self.rows[:-1] else 0
        if best == len(self.rows):
            save_checkpoint(self.out / BEST_CHECKPOINT, self.model, self.meta,
                            self.settings.storage)
        elif best != held:
            shutil.copyfile(self.out / epoch_checkpoint_name(best), self.out / BEST_CHECKPOINT)

    def _load_state(self) -> None:
        path = self._state_path()
        if not path.is_file():
            raise CheckpointError(f'--resume: no training state at {path}')
        state = torch.load(path, map_location='cpu', weights_only=True)
        if state.get('format') != STATE_FORMAT:
            raise CheckpointError(f'{path}: not an ngc_ros training state')
        saved = CheckpointMeta.from_json(state['meta'])
        changed = self.recipe.differences(saved.training.get('recipe', {}), RESUMABLE_CHANGES)
        if saved.config != self.meta.config:
            changed.insert(0, 'another network')
        if changed:
            what = f' ({"; ".join(changed)})'
            raise CheckpointError(f'{path}: was trained with another configuration{what}; '
                                  'resume with the same flags (only --epochs may change) '
                                  'or start a new --out folder')
        data = saved.training.get('data'), self.meta.training.get('data')
        if data[0] != data[1]:
            raise CheckpointError(f'{path}: was trained on other windows ({data[0]}; now '
                                  f'{data[1]}); resume with the same data flags (--data-dir, '
                                  '--window-stride, --phases, --refit ...) or start a new '
                                  '--out folder')
        self.model.load_state_dict(state['model'])
        self.optimizer.load_state_dict(state['optimizer'])
        self.scheduler.load_state_dict(state['scheduler'])
        torch.set_rng_state(state['torch_rng'])
        self.shuffle.set_state(state['shuffle_rng'])
        self.epoch = int(state['epoch'])
        self.rows = json.loads(state['log'])

    def _write_log(self) -> None:
        with open(self.out / 'log.csv', 'w', newline='') as f:
            writer = csv.DictWriter(f, fieldnames=LOG_FIELDS)
            writer.writeheader()
            writer.writerows(self.rows)
        plot_losses(self.rows, self.out / 'loss.png')

    # -- loop ------------------------------------------------------------------

    def _loader(self, dataset: WindowDataset, train: bool) -> DataLoader:
        batch = self.recipe.batch_size
        if self.group.distributed:
            sampler = DistributedSampler(dataset, self.group.world_size, self.group.rank,
                                         shuffle=train, seed=self.settings.seed)
            sampler.set_epoch(self.epoch)
            return DataLoader(dataset, batch_size=batch, sampler=sampler)
        return DataLoader(dataset, batch_size=batch, shuffle=train,
                          generator=self.shuffle if train else None)

    def _train_epoch(self, teacher_forcing: float) -> dict[str, float]:
        self.model.eval()       # the frozen modules keep their batch-norm statistics
        self.trained.train()
        sums = np.zeros(3)
        batches = self._loader(self.train_set, train=True)
        bar = tqdm(batches, desc=f'epoch {self.epoch + 1}', leave=False,
                   disable=not (self.settings.progress and self.group.is_main), mininterval=1.0)
        for observed, future, labels in bar:
            observed, future, labels = (t.to(self.device) for t in (observed, future, labels))
            total, pred, rec = self.loss_module(observed, future, labels, teacher_forcing)
            self.optimizer.zero_grad(set_to_none=True)
            total.backward()
            if self.recipe.grad_clip:
                nn.utils.clip_grad_norm_(self.trained.parameters(), self.recipe.grad_clip)
            self.optimizer.step()
            sums += (_value(total), _value(pred), _value(rec))
            bar.set_postfix(loss=f'{_value(total):.4f}', refresh=False)
        means = sums / max(1, len(batches))
        return {k: average(v, self.group, self.device)
                for k, v in zip(('train_total', 'train_pred', 'train_rec'), means, strict=True)}

    @torch.no_grad()
    def evaluate(self) -> dict[str, float]:
        """Validation losses, mean joint error (data units) and newest-frame accuracy.

        For exp-map data the error leaves out the global triples, as the benchmarks do.

        Sums and counts are all-reduced, so under torchrun every rank reports
        the whole validation set, not its own shard.
        """
        self.model.eval()
        # Per-window sums: total, prediction and recognition loss, joint error, correct; count.
        totals = np.zeros(6)
        for observed, future, labels in self._loader(self.val_set, train=False):
            observed, future, labels = (t.to(self.device) for t in (observed, future, labels))
            terms = self.model.loss(observed, future, labels, self.recipe.loss)
            out = self.model(observed)
            error = ((out.future - future) * self.std)[:, :, self.scored]
            error = error.norm(dim=-1).mean(dim=(1, 2)).sum()
            path, _ = self.model.action_decoder.crf.viterbi(out.emissions)
            n = len(labels)
            totals += (_value(terms.total) * n, _value(terms.prediction) * n,
                       _value(terms.recognition) * n, float(error),
                       int((path[:, -1] == labels[:, -1]).sum()), n)
        totals = reduce_sum(totals, self.group, self.device)
        means = totals[:5] / max(1.0, totals[5])
        return dict(zip(('val_total', 'val_pred', 'val_rec', 'val_error', 'val_accuracy'),
                        means.tolist(), strict=True))

    def run(self, epochs: int | None = None) -> list[dict[str, float]]:
        """Train until ``epochs`` (default: the recipe's) have been completed in total."""
        target = self.recipe.epochs if epochs is None else epochs
        while self.epoch < target:
            start = time.perf_counter()
            tf = teacher_forcing_probability(self.epoch, self.recipe.teacher_forcing_decay,
                                             self.recipe.teacher_forcing_start)
            row = {'epoch': self.epoch + 1, 'lr': self.optimizer.param_groups[0]['lr'],
                   'teacher_forcing': tf}
            row.update(self._train_epoch(tf))
            row.update(self.evaluate())
            self.scheduler.step()
            row['seconds'] = time.perf_counter() - start
            self.rows.append(row)
            self.epoch += 1
            self._save()
        return self.rows


def with_training_record(meta: CheckpointMeta, **record) -> CheckpointMeta:
    """A copy of ``meta`` whose provenance dict gains the given entries."""
    return replace(meta, training={**meta.training, **record})
