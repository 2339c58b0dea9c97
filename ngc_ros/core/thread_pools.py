"""CPU thread counts for torch and for numpy's BLAS, which the fused inference path uses.

The two libraries keep separate pools: torch's OpenMP threads (a count per calling
thread) and OpenBLAS's pthreads (one count for the whole process). The fused path runs
its largest products in numpy's BLAS and the smaller ones in torch between them; two
pools that both spin for work on the same cores slow each other down several times
(docs/benchmark.md), so inference gives its threads (the ``inference_threads``
parameter) to BLAS and keeps torch on one (:class:`ngc_ros.model.runner.ModelRunner`
sets torch's, the process owner BLAS's).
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
