"""torchrun / DistributedDataParallel support with no code change for single-process runs.

Under ``torchrun`` the environment carries RANK / WORLD_SIZE / LOCAL_RANK;
without them everything degrades to one process.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np
import torch
import torch.distributed as dist

from ngc_ros.model.devices import inference_device, resolve_device


@dataclass(frozen=True)
class ProcessGroup:
    """Where this process sits in the job."""

    rank: int = 0
    world_size: int = 1
    local_rank: int = 0

    @property
    def is_main(self) -> bool:
        """Only the main process writes logs, plots and checkpoints."""
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        """More than one process."""
        return self.world_size > 1


def init_process_group(device: str) -> ProcessGroup:
    """Join the torchrun job if there is one (NCCL on GPUs, Gloo on CPUs).

    ``device`` may be 'auto': it is resolved first, so that the backend and
    this process's CUDA device follow the device training will really use.
    """
    world = int(os.environ.get('WORLD_SIZE', '1'))
    if world <= 1:
        return ProcessGroup()
    group = ProcessGroup(int(os.environ['RANK']), world, int(os.environ.get('LOCAL_RANK', '0')))
    on_gpu = resolve_device(device).startswith('cuda')
    if not dist.is_initialized():
        dist.init_process_group('nccl' if on_gpu else 'gloo')
    if on_gpu:
        torch.cuda.set_device(group.local_rank)
    return group


def pick_device(requested: str, group: ProcessGroup) -> torch.device:
    """'auto' -> this process's GPU when there is one, else the CPU; a device that is not
    there is refused (`DeviceUnavailable`) before any data is loaded onto it."""
    device = inference_device(requested)
    if device.type == 'cuda' and device.index is None:
        return torch.device('cuda', group.local_rank)
    return device


def average(value: float, group: ProcessGroup, device: torch.device) -> float:
    """Mean of a scalar over all processes."""
    return float(reduce_sum(np.array([value]), group, device)[0]) / group.world_size


def reduce_sum(values: np.ndarray, group: ProcessGroup, device: torch.device) -> np.ndarray:
    """Element-wise sum of ``values`` over all processes (the values themselves when alone)."""
    if not group.distributed:
        return values
    t = torch.tensor(values, dtype=torch.float64, device=device)   # a copy, not a view
    dist.all_reduce(t)
    return t.cpu().numpy()
