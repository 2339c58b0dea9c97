"""Run a measurement on a given number of CPU threads, then restore the old counts."""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from threadpoolctl import threadpool_limits


@contextmanager
def compute_threads(count: int) -> Iterator[None]:
    """``count`` threads for torch and for numpy's BLAS (the fused path) during the block."""
    previous = torch.get_num_threads()
    torch.set_num_threads(count)
    try:
        with threadpool_limits(count, user_api='blas'):
            yield
    finally:
        torch.set_num_threads(previous)
