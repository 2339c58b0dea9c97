"""Shared test fixtures (small models and checkpoints built on the fly) and the lane markers.

Every test under ``test/unit`` is marked ``unit``, every one under ``test/integration``
``integration`` (pytest.ini), so ``-m unit`` and the folder select the same lane. Inside a
lane the tests mirror the package: ``test/<lane>/<layer>/test_<module>.py`` (see
docs/architecture.md, "Where the tests live").
"""
from __future__ import annotations

from pathlib import Path

import pytest
import torch
from bag_helpers import write_ntu_checkpoint
from model_helpers import make_meta, small_config

from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet

LANES = ('unit', 'integration')
TEST_ROOT = Path(__file__).resolve().parent


def lane_of(path: Path) -> str | None:
    """The lane of a test file: the folder under ``test/`` it lives in, at any depth."""
    try:
        parts = path.resolve().relative_to(TEST_ROOT).parts
    except ValueError:          # a file outside test/
        return None
    return parts[0] if len(parts) > 1 and parts[0] in LANES else None


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark each test with its lane, the top folder under ``test/`` it lives in."""
    for item in items:
        lane = lane_of(item.path)
        if lane is not None:
            item.add_marker(getattr(pytest.mark, lane))


@pytest.fixture
def tiny_checkpoint(tmp_path):
    """Path of a random-init checkpoint of a small model."""
    torch.manual_seed(0)
    config = small_config()
    return save_checkpoint(tmp_path / 'tiny.pt', NGCNet(config).eval(), make_meta(config))


@pytest.fixture(scope='session')
def ntu_model(tmp_path_factory):
    """A small random ntu-25 model with the CMU clips' tau and horizon (10, 10)."""
    return write_ntu_checkpoint(tmp_path_factory.mktemp('model') / 'ntu.pt')
