"""torchrun / DistributedDataParallel support with no code change for single-process runs.

Under ``torchrun`` the environment carries RANK / WORLD_SIZE / LOCAL_RANK;
without them everything degrades to one process.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

import torch
import torch.distributed as dist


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
    """Join the torchrun job if there is one (NCCL on GPUs, Gloo on CPUs)."""
    world = int(os.environ.get('WORLD_SIZE', '1'))
    if world <= 1:
        return ProcessGroup()
    group = ProcessGroup(int(os.environ['RANK']), world, int(os.environ.get('LOCAL_RANK', '0')))
    if not dist.is_initialized():
        dist.init_process_group('nccl' if device.startswith('cuda') else 'gloo')
    if device.startswith('cuda'):
        torch.cuda.set_device(group.local_rank)
    return group


def pick_device(requested: str, group: ProcessGroup) -> torch.device:
    """'auto' -> this process's GPU when there is one, else the CPU."""
    if requested == 'auto':
        requested = 'cuda' if torch.cuda.is_available() else 'cpu'
    if requested == 'cuda':
        return torch.device('cuda', group.local_rank)
    return torch.device(requested)


def average(value: float, group: ProcessGroup, device: torch.device) -> float:
    """Mean of a scalar over all processes."""
    if not group.distributed:
        return value
    t = torch.tensor([value], dtype=torch.float64, device=device)
    dist.all_reduce(t)
    return float(t) / group.world_size
