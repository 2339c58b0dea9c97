"""The names of the inference devices, checked without importing torch.

The parameter schema (:mod:`ngc_ros.pipeline.parameters`) and the tools' flags accept a
device by name before any model is loaded; whether the device exists is asked of torch
at start-up (:func:`ngc_ros.model.devices.inference_device`).
"""
from __future__ import annotations

import argparse
import re

#: The highest GPU index a name may carry: torch keeps a device index in 8 signed bits
#: and wraps larger ones to other GPUs ('cuda:256' is cuda:0) or fails to parse them
#: ('cuda:99999999999999999999' raises RuntimeError, not ValueError).
MAX_DEVICE_INDEX = 127
#: 'cpu' (ONNX Runtime), 'cuda' or 'cuda:N' (that GPU: ONNX Runtime's CUDA provider or
#: the torch network), 'auto' (the first GPU when torch sees one, else the CPU).
DEVICE_HELP = (f"'cpu', 'cuda', 'cuda:N' (N in 0..{MAX_DEVICE_INDEX}) or 'auto' (a GPU "
               'when torch sees one)')

# At most three digits (then compared with the maximum), no leading zeros: torch
# refuses 'cuda:00'.
_DEVICE = re.compile(r'cpu|auto|cuda(?::(0|[1-9][0-9]{0,2}))?')


def is_device_name(name: str) -> bool:
    """Whether ``name`` is one of the device names in :data:`DEVICE_HELP`."""
    if not isinstance(name, str):
        return False
    match = _DEVICE.fullmatch(name)
    return match is not None and (match[1] is None or int(match[1]) <= MAX_DEVICE_INDEX)


def device_name(text: str) -> str:
    """An argparse ``type``: ``text`` if it is a device name (whether the device exists
    is asked when the model loads), else a usage error naming the choices."""
    if not is_device_name(text):
        raise argparse.ArgumentTypeError(f'must be {DEVICE_HELP} (got {text!r})')
    return text
