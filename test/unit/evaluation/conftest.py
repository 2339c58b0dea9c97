"""Fixtures of the evaluation tests: a small random model over the taxonomy's classes."""
from __future__ import annotations

from pathlib import Path

import pytest
import torch
from model_helpers import make_meta, small_config

from ngc_ros.data import taxonomy
from ngc_ros.data.layouts import get_layout
from ngc_ros.model.checkpoint import save_checkpoint
from ngc_ros.model.ngc import NGCNet

NTU = get_layout('ntu-25')


def taxonomy_checkpoint(directory: Path, classifier_scale: float = 1.0) -> Path:
    """A small random ntu-25 model whose classes are the taxonomy's (tau 10, horizon 10),
    its class scores ``classifier_scale`` times as far apart as drawn."""
    torch.manual_seed(0)
    config = small_config(num_joints=25, tau=10, horizon=10, num_classes=len(taxonomy.CLASSES),
                          lstm_layers=1, edges=tuple(NTU.edges()))
    meta = make_meta(config, layout='ntu-25', joint_names=NTU.joint_names,
                     class_names=taxonomy.CLASSES, norm_mean=(0.0, 0.0, 0.0),
                     norm_std=(0.5, 0.5, 0.5), heading_joints=(0, 12, 16),
                     taxonomy=dict(taxonomy.TAXONOMY))
    model = NGCNet(config).eval()
    with torch.no_grad():
        model.action_decoder.classifier.weight.mul_(classifier_scale)
    return save_checkpoint(directory / 'taxonomy.pt', model, meta)


@pytest.fixture(scope='module')
def taxonomy_model(tmp_path_factory):
    """:func:`taxonomy_checkpoint` as drawn."""
    return taxonomy_checkpoint(tmp_path_factory.mktemp('model'))


@pytest.fixture(scope='module')
def decisive_taxonomy_model(tmp_path_factory):
    """:func:`taxonomy_checkpoint` with class scores 10 times as far apart: its labels
    change with the motion where the drawn one's stay near a tie."""
    return taxonomy_checkpoint(tmp_path_factory.mktemp('model'), 10.0)
