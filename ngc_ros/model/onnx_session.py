"""One ONNX Runtime session over the exported network graph, numpy in and out.

The session runs the graph of :mod:`ngc_ros.model.onnx_graph` with the thread settings
the node's parameters give: ``threads`` intra-op threads (the ``inference_threads``
parameter; 0 = ONNX Runtime's default, one per physical core), one inter-op thread and
sequential execution, so a tick never spreads over more cores than it was given.

On ``cuda`` it runs on ONNX Runtime's CUDA execution provider, which only the optional
``onnxruntime-gpu`` wheel has (:func:`cuda_provider_available`).

A session's threads do not survive ``fork``, and a child that frees the session it
inherited waits forever for them to join. So the session is closed just before a fork
and opened again after it in the parent; a forked child (replay's worker processes)
opens its own from the same bytes on its first call.
"""
from __future__ import annotations

import os
import weakref
from typing import NamedTuple

import numpy as np
import onnxruntime as ort

from ngc_ros.model.onnx_graph import INPUT, OUTPUTS, GraphError, first_line

CUDA_PROVIDER = 'CUDAExecutionProvider'
CPU_PROVIDER = 'CPUExecutionProvider'
#: ONNX Runtime's log level for the session: errors only (its warnings about nodes it
#: places on the CPU are about shape ops and would print on every start).
LOG_ERRORS_ONLY = 3


def cuda_provider_available() -> bool:
    """Whether this ONNX Runtime build has the CUDA execution provider (onnxruntime-gpu)."""
    return CUDA_PROVIDER in ort.get_available_providers()


class GraphOutputs(NamedTuple):
    """One run of the graph (:data:`~ngc_ros.model.onnx_graph.OUTPUTS`), numpy arrays."""

    future: np.ndarray       # (B, H, N, 3) float32, the caller's units
    emissions: np.ndarray    # (B, tau, C) float32
    label_path: np.ndarray   # (B, tau) int64, the CRF's Viterbi path
    scores: np.ndarray       # (B, C) float32, the CRF's newest-frame marginals


class OnnxNetwork:
    """``graph`` in an InferenceSession: observed windows -> :class:`GraphOutputs`."""

    def __init__(self, graph: bytes, threads: int = 0, gpu_index: int | None = None) -> None:
        """Open the session now (an unloadable graph raises GraphError here, not later);
        ``gpu_index`` None runs on the CPU, a number on that CUDA GPU."""
        if threads < 0:
            raise ValueError(f'threads must be >= 0 (got {threads})')
        self.graph = graph
        self.threads = threads
        self.gpu_index = gpu_index
        self._session: ort.InferenceSession | None = self._open()
        _close_across_forks(self)

    @property
    def session(self) -> ort.InferenceSession:
        """The open session (opened here in a forked child, on first use)."""
        if self._session is None:
            self._session = self._open()
        return self._session

    @property
    def providers(self) -> list[str]:
        """The execution providers the session runs on, preferred first."""
        return self.session.get_providers()

    def _open(self) -> ort.InferenceSession:
        options = ort.SessionOptions()
        options.intra_op_num_threads = self.threads
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        options.log_severity_level = LOG_ERRORS_ONLY
        providers: list = [CPU_PROVIDER]
        if self.gpu_index is not None:
            providers.insert(0, (CUDA_PROVIDER, {'device_id': self.gpu_index}))
        try:
            return ort.InferenceSession(self.graph, options, providers=providers)
        except Exception as error:  # noqa: BLE001 - ORT raises its own pybind types
            raise GraphError(f'ONNX Runtime cannot load the graph: {first_line(error)}') \
                from None

    def __call__(self, observed: np.ndarray) -> GraphOutputs:
        """(B, tau, N, 3) float32 windows -> the graph's outputs."""
        return GraphOutputs(*self.session.run(list(OUTPUTS), {INPUT: observed}))


def _close_across_forks(network: OnnxNetwork) -> None:
    """Close ``network``'s session before each fork; reopen it after, in the parent.

    Held by a weak reference: a network no longer used is freed as usual, and its hooks
    (which os.register_at_fork keeps for the life of the process) then do nothing.
    """
    ref = weakref.ref(network)

    def close() -> None:
        if (alive := ref()) is not None:
            alive._session = None

    def reopen() -> None:
        if (alive := ref()) is not None:
            alive._session = alive._open()

    os.register_at_fork(before=close, after_in_parent=reopen)
