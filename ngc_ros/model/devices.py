"""Which torch device a model runs on, refused clearly when it is not there.

Inference on the CPU runs the exported graph in ONNX Runtime (:mod:`ngc_ros.model.runner`);
on a GPU the same graph on ONNX Runtime's CUDA provider where onnxruntime-gpu is
installed, else the torch network there, batch and all; only the outputs come back to
the host. Training resolves 'auto' the same way.
"""
from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch

from ngc_ros.model.device_names import DEVICE_HELP, is_device_name


class DeviceUnavailable(ValueError):
    """The requested device does not exist on this machine or in this torch build."""


def resolve_device(requested: str) -> str:
    """'auto' -> 'cuda' when torch sees a GPU, else 'cpu'; any other name unchanged."""
    if requested == 'auto':
        return 'cuda' if torch.cuda.is_available() else 'cpu'
    return requested


def inference_device(requested: str) -> torch.device:
    """The torch device for ``requested`` (see :data:`DEVICE_HELP`), checked to exist."""
    if not is_device_name(requested):
        raise ValueError(f'device must be {DEVICE_HELP} (got {requested!r})')
    device = torch.device(resolve_device(requested))
    if device.type == 'cuda':
        if not torch.cuda.is_available():
            raise DeviceUnavailable(
                f'device {requested!r}: torch {torch.__version__} sees no CUDA GPU '
                '(a CPU-only build, or no GPU on this machine); use device cpu')
        count = torch.cuda.device_count()
        if device.index is not None and device.index >= count:
            raise DeviceUnavailable(f'device {requested!r}: torch sees {count} CUDA GPU(s), '
                                    f'numbered 0..{count - 1}')
    return device


@contextmanager
def strict_float32(device: torch.device) -> Iterator[None]:
    """float32 arithmetic on ``device`` for the block: on a GPU, cuDNN (the LSTMs) would
    otherwise be free to use TF32, ~1e-3 off float32; on the CPU nothing changes."""
    if device.type == 'cuda':
        with torch.backends.cudnn.flags(enabled=True, allow_tf32=False):
            yield
    else:
        yield
