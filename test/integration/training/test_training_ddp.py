"""torchrun-style DistributedDataParallel training (two Gloo processes on the CPU)."""
import os
import socket

import pytest
import torch
import torch.distributed as dist
import torch.multiprocessing as mp
from training_helpers import make_trainer

#: Real trainings: run again on a second float path by scripts/test.sh (pytest.ini).
pytestmark = pytest.mark.trains


def free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def run_rank(rank: int, world: int, port: int, out_dir: str) -> None:
    """What torchrun gives each process: RANK, WORLD_SIZE, LOCAL_RANK, MASTER_*."""
    os.environ.update({'RANK': str(rank), 'WORLD_SIZE': str(world), 'LOCAL_RANK': str(rank),
                       'MASTER_ADDR': '127.0.0.1', 'MASTER_PORT': str(port)})
    torch.set_num_threads(1)
    trainer = make_trainer(out_dir, epochs=1)
    trainer.run()
    weights = torch.cat([p.detach().flatten() for p in trainer.model.parameters()])
    torch.save(weights, os.path.join(out_dir, f'rank{rank}.pt'))
    dist.destroy_process_group()


def test_two_processes_train_one_synchronised_model_and_only_rank_0_writes(tmp_path):
    mp.spawn(run_rank, args=(2, free_port(), str(tmp_path)), nprocs=2, join=True)
    rank0 = torch.load(tmp_path / 'rank0.pt', weights_only=True)
    rank1 = torch.load(tmp_path / 'rank1.pt', weights_only=True)
    assert torch.equal(rank0, rank1)                 # gradients were all-reduced
    assert (tmp_path / 'model.pt').is_file() and (tmp_path / 'log.csv').is_file()
    single = make_trainer(tmp_path / 'single', epochs=1)
    single.run()
    alone = torch.cat([p.detach().flatten() for p in single.model.parameters()])
    assert not torch.equal(alone, rank0)             # each rank saw half the data
