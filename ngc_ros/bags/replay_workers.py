"""Offline replay's network calls, in this process or in forked worker processes.

Replay closes its queued ticks into groups (``batch_size`` windows, or fewer before a
diagnostics report) and hands each group's windows to a `Network`. `InlineNetwork`
runs them at once, here. `WorkerNetwork` sends them to worker processes forked from
this one after the model is loaded (nothing is re-imported or re-read there) and lets
replay go on decoding and pushing the next messages while they compute; replay ends
the groups in message order as their answers come back. Each group is one call on the
same model with the same thread count in either case, so the outputs are the same bits
whichever network, and however many workers, ran it.

Workers are forked, not spawned: a fresh interpreter would spend seconds importing torch
and loading the checkpoint, longer than a whole replay of a short bag. The pool is
created before replay starts any thread of its own (the progress bar's monitor), so the
fork copies no lock held by another thread.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol

import numpy as np

from ngc_ros.core.predictor_core import infer_window_lists
from ngc_ros.core.thread_pools import limit_blas_threads
from ngc_ros.model.runner import Inference, ModelRunner

#: The runner a forked worker inherits (set in the parent just before the fork).
_WORKER_RUNNER: ModelRunner | None = None


class Result(Protocol):
    """A group's answer, now or later (``multiprocessing``'s AsyncResult has this shape)."""

    def ready(self) -> bool:
        """Whether ``get`` would return at once."""

    def get(self) -> list[Inference | None]:
        """One output per window list of the group, None for an empty list."""


class Network(Protocol):
    """Where replay's network calls run."""

    #: Groups that may be in flight before replay waits for the oldest (0: none).
    in_flight: int

    def submit(self, window_lists: list[list[np.ndarray]], batch_size: int) -> Result:
        """Start the calls for one group of ticks' windows."""

    def close(self) -> None:
        """Release the workers, if any."""


class _Done:
    """A result that is already there."""

    def __init__(self, outputs: list[Inference | None]) -> None:
        self._outputs = outputs

    def ready(self) -> bool:
        return True

    def get(self) -> list[Inference | None]:
        return self._outputs


class InlineNetwork:
    """Every call in this process, when submitted: replay's one-process behaviour."""

    in_flight = 0

    def __init__(self, runner: ModelRunner) -> None:
        self.runner = runner

    def submit(self, window_lists: list[list[np.ndarray]], batch_size: int) -> Result:
        return _Done(infer_window_lists(self.runner, window_lists, batch_size))

    def close(self) -> None:
        pass


def _infer_in_worker(window_lists: list[list[np.ndarray]], batch_size: int
                     ) -> list[Inference | None]:
    """The worker's side of `WorkerNetwork.submit`."""
    return infer_window_lists(_WORKER_RUNNER, window_lists, batch_size)


def _start_worker(threads: int) -> None:
    """Give the forked worker the parent's thread counts (torch's come with the fork)."""
    limit_blas_threads(threads)


class WorkerNetwork:
    """Calls in ``workers`` forked processes; up to ``workers`` groups in flight."""

    def __init__(self, runner: ModelRunner, workers: int, threads: int) -> None:
        global _WORKER_RUNNER
        if workers < 2:
            raise ValueError(f'a worker pool needs at least 2 workers (got {workers})')
        self.in_flight = workers
        _WORKER_RUNNER = runner  # kept while the pool lives: a replaced worker forks anew
        self._pool = multiprocessing.get_context('fork').Pool(workers, _start_worker,
                                                              (threads,))

    def submit(self, window_lists: list[list[np.ndarray]], batch_size: int) -> Result:
        return self._pool.apply_async(_infer_in_worker, (window_lists, batch_size))

    def close(self) -> None:
        global _WORKER_RUNNER
        self._pool.close()
        self._pool.join()
        _WORKER_RUNNER = None


def replay_network(runner: ModelRunner, workers: int, threads: int) -> Network:
    """`InlineNetwork` for 1 worker, else a `WorkerNetwork` of ``workers`` processes."""
    if workers < 1:
        raise ValueError(f'workers must be >= 1 (got {workers})')
    return InlineNetwork(runner) if workers == 1 else WorkerNetwork(runner, workers, threads)


@contextmanager
def network_closed(network: Network) -> Iterator[Network]:
    """``network`` for the block, closed after it (its workers joined), whatever happens."""
    try:
        yield network
    finally:
        network.close()
