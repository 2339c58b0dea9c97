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
and loading the checkpoint, longer than a whole replay of a short bag. They are forked
before replay starts any thread of its own (the progress bar's monitor), so the fork
copies no lock held by another Python thread; the numeric libraries' own thread pools
do not survive a fork, so each worker sets its thread counts again before its first
call. An error in a worker is raised in replay with the worker's traceback.
"""

from __future__ import annotations

import multiprocessing
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from multiprocessing.connection import Connection
from typing import Protocol

import numpy as np

from ngc_ros.core.predictor_core import infer_window_lists
from ngc_ros.core.thread_pools import compute_threads
from ngc_ros.model.runner import Inference, ModelRunner


class Result(Protocol):
    """A group's answer: there already (in this process) or later (from a worker)."""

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


class WorkerFailed(RuntimeError):
    """A worker process raised; the message carries its traceback."""


def _serve(runner: ModelRunner, threads: int, connection: Connection) -> None:
    """A worker's loop: window lists in, outputs (or the error) out, until told to stop."""
    # Set again in the child: an OpenMP team the parent ever ran with more threads does
    # not survive the fork, and a parallel region sized for it would wait for it forever.
    with compute_threads(threads):
        while (request := connection.recv()) is not None:
            window_lists, batch_size = request
            try:
                connection.send((True, infer_window_lists(runner, window_lists, batch_size)))
            except Exception:  # noqa: BLE001 - handed to replay, which raises it
                connection.send((False, traceback.format_exc()))
    connection.close()


class _Pending:
    """The answer of one worker to one group; the worker answers its groups in order."""

    def __init__(self, connection: Connection) -> None:
        self._connection = connection
        self._outputs: list[Inference | None] | None = None

    def ready(self) -> bool:
        return self._outputs is not None or self._connection.poll()

    def get(self) -> list[Inference | None]:
        if self._outputs is None:
            ok, payload = self._connection.recv()
            if not ok:
                raise WorkerFailed(f'a replay worker failed:\n{payload}')
            self._outputs = payload
        return self._outputs


class WorkerNetwork:
    """Calls in ``workers`` forked processes, handed out in turn, up to two groups in
    flight per worker (one computing, one queued, so that no worker waits on replay).

    Each worker has its own pipe, written and read by replay's own thread only (no
    helper threads competing with it for the interpreter), and replay takes the
    answers in the order it submitted the groups.
    """

    def __init__(self, runner: ModelRunner, workers: int, threads: int) -> None:
        if workers < 1:
            raise ValueError(f'a worker pool needs at least 1 worker (got {workers})')
        self.in_flight = 2 * workers
        context = multiprocessing.get_context('fork')
        self._connections: list[Connection] = []
        self._processes = []
        for _ in range(workers):
            ours, theirs = context.Pipe()
            process = context.Process(target=_serve, args=(runner, threads, theirs),
                                      daemon=True)
            process.start()
            theirs.close()
            self._connections.append(ours)
            self._processes.append(process)
        self._next = 0

    def submit(self, window_lists: list[list[np.ndarray]], batch_size: int) -> Result:
        connection = self._connections[self._next]
        self._next = (self._next + 1) % len(self._connections)
        connection.send((window_lists, batch_size))
        return _Pending(connection)

    def close(self) -> None:
        for connection in self._connections:
            try:
                connection.send(None)
            except OSError:  # the worker is gone already
                pass
        for process in self._processes:
            process.join(timeout=10)
            if process.is_alive():
                process.kill()
                process.join()
        for connection in self._connections:
            connection.close()


def replay_network(runner: ModelRunner, workers: int, threads: int) -> Network:
    """`InlineNetwork` for 0 workers, else a `WorkerNetwork` of ``workers`` processes."""
    return InlineNetwork(runner) if workers == 0 else WorkerNetwork(runner, workers, threads)


@contextmanager
def network_closed(network: Network) -> Iterator[Network]:
    """``network`` for the block, closed after it (its workers joined), whatever happens."""
    try:
        yield network
    finally:
        network.close()
