"""Random-init checkpoints of the benchmarked shapes, and skeleton motion to feed them.

Latency does not depend on the weights, so any (N, tau, horizon) gets a fresh model.
N = 25 uses the real NTU-25 layout; other joint counts extend it with extra joints that
hang off NTU joints (``ntu-25+k``), so the same synthetic NTU motion drives every shape.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from ngc_ros.data.clip_windows import heading_joints
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.synthetic import SYNTHETIC_CLASSES, generate_sequence
from ngc_ros.model.checkpoint import CheckpointMeta, save_checkpoint
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.ngc import NGCNet

BASE_LAYOUT = 'ntu-25'
FRAME_PERIOD_S = 0.04
#: Synthetic actions (name, seconds) of the benchmark's motion, looped as needed.
MOTION_SCRIPT = (('walk', 8.0), ('wave', 6.0), ('squat', 6.0), ('reach', 6.0))


def _extra_parents(num_joints: int, base_joints: int) -> list[int]:
    """The NTU joint each extra joint copies: 0, 1, 2, ... cyclically."""
    return [i % base_joints for i in range(num_joints - base_joints)]


def bench_meta(num_joints: int, tau: int, horizon: int) -> CheckpointMeta:
    """Metadata of a paper-sized NGC model of this shape (N >= 25), default hyper-parameters."""
    base = get_layout(BASE_LAYOUT)
    if num_joints < base.num_joints:
        raise ValueError(f'num_joints must be >= {base.num_joints} (got {num_joints})')
    extra = _extra_parents(num_joints, base.num_joints)
    edges = base.edges() + tuple((base.num_joints + i, parent) for i, parent in enumerate(extra))
    names = base.joint_names + tuple(f'extra_{i}' for i in range(len(extra)))
    config = NGCConfig(num_joints=num_joints, tau=tau, horizon=horizon,
                       num_classes=len(SYNTHETIC_CLASSES), edges=edges)
    layout = BASE_LAYOUT if not extra else f'{BASE_LAYOUT}+{len(extra)}'
    return CheckpointMeta(config=config, layout=layout, joint_names=names,
                          frame_period_s=FRAME_PERIOD_S, class_names=SYNTHETIC_CLASSES,
                          heading_joints=heading_joints(base),
                          training={'command': 'random init (ngc_ros.bench.shapes)'})


def bench_checkpoint(path: Path, num_joints: int, tau: int, horizon: int,
                     seed: int = 0) -> Path:
    """Write a random-init checkpoint of :func:`bench_meta`'s model."""
    meta = bench_meta(num_joints, tau, horizon)
    torch.manual_seed(seed)
    return save_checkpoint(path, NGCNet(meta.config).eval(), meta)


def skeleton_motion(num_joints: int, fps: float, seed: int = 0) -> np.ndarray:
    """Synthetic NTU-25 motion at ``fps``, metres z up, as (T, num_joints, 3)."""
    positions = generate_sequence(seed, MOTION_SCRIPT, fps=fps, layout=BASE_LAYOUT).positions
    extra = _extra_parents(num_joints, positions.shape[1])
    return np.concatenate((positions, positions[:, extra]), axis=1)
