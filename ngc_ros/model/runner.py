"""Numpy-in, numpy-out inference around a loaded NGC checkpoint.

Two engines run the same torch network:

* ``onnx`` (a loaded checkpoint's default): the network exported to ONNX at load time
  (:mod:`ngc_ros.model.onnx_graph`) in an ONNX Runtime session
  (:mod:`ngc_ros.model.onnx_session`), coordinate normalisation included, at the
  requested precision (:mod:`ngc_ros.model.precision`), the CRF's Viterbi path and
  newest-frame marginals included (the torch CRF's recursions, exported with the
  network). On a GPU it needs onnxruntime-gpu;
* ``torch``: the torch modules themselves, for a model that may still train (the
  export is a snapshot of the weights) and for a GPU without onnxruntime-gpu.

The pose normalisation (root-relative, canonical heading) belongs to the caller (the
inference core and the data pipeline share it).
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import torch

from ngc_ros.model.checkpoint import CheckpointError, CheckpointMeta, load_model
from ngc_ros.model.devices import inference_device, strict_float32
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.onnx_graph import GraphError, export_graph
from ngc_ros.model.onnx_session import OnnxNetwork, cuda_provider_available
from ngc_ros.model.precision import check_precision, graph_at

DEFAULT_MODEL = 'default_model.pt'
ENGINES = ('onnx', 'torch')


def default_model_path() -> Path:
    """The embedded default model shipped inside the package."""
    path = Path(str(resources.files('ngc_ros') / 'resources' / DEFAULT_MODEL))
    if not path.is_file():
        raise CheckpointError(f'embedded default model missing: {path} (reinstall ngc_ros, '
                              'or run the training command in the README)')
    return path


def default_engine(device: torch.device) -> str:
    """'onnx' on the CPU, and on a GPU where onnxruntime-gpu is installed; else 'torch'."""
    return 'onnx' if device.type == 'cpu' or cuda_provider_available() else 'torch'


@dataclass
class Inference:
    """Batched model output in the caller's units."""

    future: np.ndarray        # (B, H, N, 3)
    label_path: np.ndarray    # (B, tau) int64, Viterbi path
    scores: np.ndarray        # (B, C) float64, newest-frame class probabilities


class ModelRunner:
    """Runs one NGC network on observed windows given as numpy arrays."""

    def __init__(self, model: NGCNet, meta: CheckpointMeta, engine: str = 'torch',
                 precision: str = 'float32', device: str = 'cpu', threads: int = 0) -> None:
        """Run ``model`` with ``engine`` on ``device`` ('cpu', 'cuda', 'cuda:N', 'auto').

        ``onnx`` exports ``model`` now: later changes to its weights are not seen (a
        model that still trains runs on ``torch``, the default here; a loaded checkpoint
        is frozen, :meth:`from_checkpoint` picks ``onnx``). ``torch`` on a GPU moves
        ``model`` itself there (``Module.to`` works in place) and runs it in float32,
        TF32 off. ``precision`` other than float32 runs on ``onnx`` on the CPU only.
        ``threads``: CPU threads for inference (0 = the library's default); ONNX Runtime
        takes them when the session opens, torch in whichever thread calls infer() (it
        keeps the count per thread). A device that is not there raises
        `DeviceUnavailable`, a graph that cannot be made or loaded `GraphError`.
        """
        if engine not in ENGINES:
            raise ValueError(f'engine must be one of {", ".join(ENGINES)} (got {engine!r})')
        check_precision(precision)
        #: Where the network runs; inputs go there and outputs come back as numpy.
        self.device = inference_device(device)
        on_gpu = self.device.type == 'cuda'
        if precision != 'float32' and (engine == 'torch' or on_gpu):
            raise ValueError(f'precision {precision} runs on ONNX Runtime on the CPU only '
                             f'(engine onnx, device cpu; asked: {engine} on {device})')
        if engine == 'onnx' and on_gpu and not cuda_provider_available():
            raise ValueError(f'device {device}: this ONNX Runtime has no CUDA provider '
                             '(install onnxruntime-gpu, requirements-gpu.txt, or use the '
                             'torch engine)')
        self.engine, self.precision, self.threads, self.meta = engine, precision, threads, meta
        self.model = model.eval()
        #: The ONNX Runtime session (None on the torch engine).
        self.network: OnnxNetwork | None = None
        if engine == 'onnx':
            graph = graph_at(export_graph(self.model, meta.norm_mean, meta.norm_std), precision)
            self.network = OnnxNetwork(graph, threads,
                                       (self.device.index or 0) if on_gpu else None)
            return
        self.model.to(self.device)
        shape = (-1, 3) if len(meta.norm_mean) == meta.config.pose_size else (3,)
        self._mean = torch.tensor(meta.norm_mean, dtype=torch.float32,
                                  device=self.device).reshape(shape)
        self._std = torch.tensor(meta.norm_std, dtype=torch.float32,
                                 device=self.device).reshape(shape)

    @classmethod
    def from_checkpoint(cls, path: str | Path | None = None, precision: str = 'float32',
                        device: str = 'cpu', threads: int = 0,
                        engine: str | None = None) -> ModelRunner:
        """Load a checkpoint (None = the embedded default model) and run it with
        ``engine`` (None: :func:`default_engine` for the device). ``device`` 'auto' with
        a reduced ``precision`` means the CPU (the precisions are the CPU's).

        A checkpoint whose network cannot be exported to ONNX or loaded by ONNX Runtime
        raises CheckpointError, one line naming the file."""
        path = default_model_path() if path is None else Path(path)
        model, meta = load_model(path)
        if device == 'auto' and precision != 'float32':
            device = 'cpu'
        engine = engine or default_engine(inference_device(device))
        try:
            return cls(model, meta, engine, precision, device, threads)
        except GraphError as error:
            raise CheckpointError(f'{path}: cannot run it in ONNX Runtime: {error}') from None

    @property
    def crf_transitions(self) -> np.ndarray:
        """The CRF's learnt (from, to) transition potentials, (C, C) float64, as of now."""
        return self.model.action_decoder.crf.transitions.detach().double().cpu().numpy()

    def _windows(self, observed: np.ndarray) -> np.ndarray:
        """``observed`` as a contiguous float32 batch (B, tau, N, 3), shape checked."""
        c = self.meta.config
        x = np.ascontiguousarray(observed, dtype=np.float32)
        if x.ndim == 3:
            x = x[None]
        if x.shape[1:] != (c.tau, c.num_joints, 3):
            raise ValueError(f'observed must be (B, {c.tau}, {c.num_joints}, 3), got {x.shape}')
        return x

    def infer(self, observed: np.ndarray, recognise: bool = True) -> Inference:
        """Predict the future and decode the action path for a batch of windows.

        Without ``recognise`` no path or scores are returned; on ``onnx`` the graph still
        computes them (one graph for both; its CRF is a few percent of a call)."""
        x = self._windows(observed)
        if self.network is not None:
            out = self.network(x)
            future = out.future.astype(np.float64)
            if not recognise:
                return _motion_only(future)
            return Inference(future, out.label_path.astype(np.int64, copy=False),
                             out.scores.astype(np.float64))
        return self._infer_torch(x, recognise)

    @torch.inference_mode()
    def _infer_torch(self, x: np.ndarray, recognise: bool) -> Inference:
        """The torch engine's infer()."""
        if self.threads and torch.get_num_threads() != self.threads:
            torch.set_num_threads(self.threads)
        normalised = (torch.from_numpy(x).to(self.device) - self._mean) / self._std
        with strict_float32(self.device):
            out = self.model(normalised, recognise=recognise)
        future = (out.future * self._std + self._mean).double().cpu().numpy()
        if out.emissions is None:
            return _motion_only(future)
        crf = self.model.action_decoder.crf
        path, _ = crf.viterbi(out.emissions)
        scores = crf.last_frame_marginals(out.emissions)
        return Inference(future, path.cpu().numpy(), scores.double().cpu().numpy())

    def predict(self, observed: np.ndarray) -> np.ndarray:
        """Future frames only, (B, H, N, 3)."""
        return self.infer(observed, recognise=False).future

    def classify(self, observed: np.ndarray) -> np.ndarray:
        """Label of the newest frame of each window's Viterbi path, (B,)."""
        return self.infer(observed).label_path[:, -1]


def _motion_only(future: np.ndarray) -> Inference:
    """An Inference without labels (empty path and scores)."""
    b = future.shape[0]
    return Inference(future, np.zeros((b, 0), np.int64), np.zeros((b, 0)))
