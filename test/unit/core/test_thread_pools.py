"""compute_threads sets torch's and numpy's BLAS pools for a block and restores them."""
import torch
from threadpoolctl import threadpool_info

from ngc_ros.core.thread_pools import compute_threads


def _blas_threads() -> list[int]:
    return [pool['num_threads'] for pool in threadpool_info() if pool['user_api'] == 'blas']


def test_compute_threads_sets_both_pools_and_restores_them():
    before_torch, before_blas = torch.get_num_threads(), _blas_threads()
    target = 2 if before_torch == 1 else 1
    with compute_threads(target):
        assert torch.get_num_threads() == target and set(_blas_threads()) == {target}
    assert torch.get_num_threads() == before_torch and _blas_threads() == before_blas
