"""Small model configs and checkpoint metadata for tests of both lanes."""
from __future__ import annotations

import numpy as np

from ngc_ros.model.checkpoint import CheckpointMeta
from ngc_ros.model.config import NGCConfig


def chain_edges(num_joints: int) -> tuple[tuple[int, int], ...]:
    """A simple chain skeleton: joint i's parent is i - 1."""
    return tuple((i, i - 1) for i in range(1, num_joints))


def small_config(**changes) -> NGCConfig:
    """A paper-shaped config with a small joint count, for fast tests."""
    values = dict(num_joints=5, tau=6, horizon=4, num_classes=3, lstm_layers=2,
                  edges=chain_edges(5))
    values.update(changes)
    return NGCConfig(**values)


#: The coverage levels of :func:`bound_table`.
BOUND_LEVELS = (0.5, 0.9, 0.99)


def bound_table(config: NGCConfig) -> tuple:
    """Made-up calibrated radii (levels x horizon x joints) for :data:`BOUND_LEVELS`:
    larger at farther steps and higher levels, as held-out errors give them."""
    steps = np.arange(1, config.horizon + 1)[:, None] * np.ones(config.num_joints)
    return tuple(tuple(tuple(row) for row in (0.02 * scale * steps).tolist())
                 for scale in (1.0, 2.0, 3.0))


def make_meta(config: NGCConfig, **changes) -> CheckpointMeta:
    """Metadata with made-up names for a config."""
    values = dict(config=config, layout='test-chain',
                  joint_names=tuple(f'j{i}' for i in range(config.num_joints)),
                  frame_period_s=0.04,
                  class_names=tuple(f'c{i}' for i in range(config.num_classes)),
                  norm_mean=(0.1, -0.2, 0.3), norm_std=(0.5, 0.5, 0.25),
                  heading_joints=(0, 1, 2))
    values.update(changes)
    return CheckpointMeta(**values)


def assert_gpu_matches_the_cpu(gpu) -> None:
    """``gpu`` (a runner of the default model on a GPU) gives the CPU runner's outputs on
    33 random windows, within float tolerance (labels on > 99 % of the frames)."""
    from ngc_ros.model.runner import ModelRunner

    cpu = ModelRunner.from_checkpoint()
    c = cpu.meta.config
    windows = np.random.default_rng(2).normal(scale=0.3, size=(33, c.tau, c.num_joints, 3))
    on_cpu, on_gpu = cpu.infer(windows), gpu.infer(windows)
    np.testing.assert_allclose(on_gpu.future, on_cpu.future, atol=1e-4)
    np.testing.assert_allclose(on_gpu.scores, on_cpu.scores, atol=1e-4)
    assert (on_gpu.label_path == on_cpu.label_path).mean() > 0.99
