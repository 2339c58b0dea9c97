"""CPU thread counts for torch and for numpy's BLAS, for the work around the network.

The network runs in ONNX Runtime, whose session takes its intra-op threads when it opens
(:mod:`ngc_ros.model.onnx_session`). torch (the training, the torch engine) and numpy's
BLAS (resampling, the body frame, the CRF decode) keep pools of their own: torch's
OpenMP threads (a count per calling thread) and OpenBLAS's pthreads (one count for the
whole process). Pools that spin for work on the same cores slow each other down several
times (docs/benchmark.md), so a process that computes fixes both counts here.
"""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch
from threadpoolctl import threadpool_limits


@contextmanager
def compute_threads(count: int) -> Iterator[None]:
    """``count`` threads for torch and for numpy's BLAS during the block, then the old counts."""
    previous = torch.get_num_threads()
    torch.set_num_threads(count)
    try:
        with threadpool_limits(count, user_api='blas'):
            yield
    finally:
        torch.set_num_threads(previous)


def limit_blas_threads(count: int) -> None:
    """``count`` BLAS threads for the rest of the process (0 leaves the library's default).

    For a process that exists to run one model, such as the node; a library call that
    only borrows the CPU uses :func:`compute_threads` instead.
    """
    if count:
        threadpool_limits(count, user_api='blas')
