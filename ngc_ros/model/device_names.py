"""The names of the inference devices, checked without importing torch.

The parameter schema (:mod:`ngc_ros.pipeline.parameters`) and the tools' flags accept a
device by name before any model is loaded; whether the device exists is asked of torch
at start-up (:func:`ngc_ros.model.devices.inference_device`).
"""
from __future__ import annotations

import argparse
import re

#: 'cpu' (the fused numpy path), 'cuda' or 'cuda:N' (the plain torch network on that
#: GPU), 'auto' (the first GPU when torch sees one, else the CPU).
DEVICE_HELP = "'cpu', 'cuda', 'cuda:N' or 'auto' (a GPU when torch sees one)"

_DEVICE = re.compile(r'cpu|auto|cuda(:\d+)?')


def is_device_name(name: str) -> bool:
    """Whether ``name`` is one of the device names in :data:`DEVICE_HELP`."""
    return isinstance(name, str) and _DEVICE.fullmatch(name) is not None


def device_name(text: str) -> str:
    """An argparse ``type``: ``text`` if it is a device name (whether the device exists
    is asked when the model loads), else a usage error naming the choices."""
    if not is_device_name(text):
        raise argparse.ArgumentTypeError(f'must be {DEVICE_HELP} (got {text!r})')
    return text
