"""What the numbers were measured on: CPU, cores, load, library versions, command line."""
from __future__ import annotations

import os
import platform
import shlex
import sys
from importlib import metadata
from pathlib import Path

import torch

from ngc_ros.model.devices import inference_device

LIBRARIES = ('torch', 'numpy', 'rclpy')


def cpu_model() -> str:
    """The CPU's marketing name from /proc/cpuinfo (the platform's name elsewhere)."""
    cpuinfo = Path('/proc/cpuinfo')
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    return platform.processor() or platform.machine()


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return 'not installed'


def load_row(when: str) -> tuple[str, str]:
    """The system load average now: other processes share the cores the figures need."""
    return (f'load average at {when} (1, 5, 15 min)',
            ', '.join(f'{v:.2f}' for v in os.getloadavg()))


def machine_rows(argv: list[str], device: str = 'cpu') -> list[tuple[str, str]]:
    """(field, value) rows describing this run, the load at its start included, and the
    GPU by name when ``device`` is one."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else os.cpu_count()
    rows = [('CPU', cpu_model()),
            ('cores', f'{os.cpu_count()} logical, {usable} usable by this process'),
            load_row('start'),
            ('python', platform.python_version())]
    rows += [(name, _version(name)) for name in LIBRARIES]
    rows.append(('command', shlex.join([sys.argv[0], *argv])))
    target = inference_device(device)
    if target.type == 'cuda':
        rows.append(('GPU', torch.cuda.get_device_name(target)))
    return rows
