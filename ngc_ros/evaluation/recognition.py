"""NTU RGB+D top-1 action-recognition accuracy on the cross-subject / cross-view splits.

A classifier sees one observed window per sample, ``(B, tau, 25, 3)`` metres,
and returns 0-based class indices ``(B,)``; sample ``s`` counts as correct when
the index equals ``s.action - 1`` (NTU numbers actions A001.. from 1).

The paper does not say which frames of a variable-length sample the network
observes. Here it is body slot 0 (the NTU reader puts the most moving body
there; training uses the same slot), ``tau`` consecutive frames centred in the
recording; a recording shorter than ``tau`` is padded by repeating its last
frame. Training slides windows over whole samples, so the centred window is one
of the kinds of window the model was trained on.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.data.motion_text import MissingMotionFileError, check_names

NTU_JOINTS = 25
PROTOCOLS = ('CS', 'CV')


class ActionClassifier(Protocol):
    """Anything that labels observed skeleton windows; ``name`` labels its table row."""

    name: str

    def classify(self, observed: np.ndarray) -> np.ndarray:
        """0-based class indices ``(B,)`` for windows ``(B, tau, 25, 3)``."""
        ...


class LabelledSkeleton(Protocol):
    """The part of ``ngc_ros.data.ntu.NtuSkeleton`` the accuracy needs."""

    joints: np.ndarray  # (T, bodies, 25, 3), metres
    action: int  # 1-based NTU action number


def observed_window(joints: np.ndarray, tau: int) -> np.ndarray:
    """The centred ``(tau, 25, 3)`` window of body slot 0, turned from the Kinect's y-up
    camera frame to the package's z-up convention (as training does)."""
    joints = np.asarray(joints, dtype=np.float64)
    if joints.ndim != 4 or joints.shape[2:] != (NTU_JOINTS, 3) or joints.shape[0] == 0:
        raise ValueError(f'NTU joints must be (frames >= 1, bodies, {NTU_JOINTS}, 3), '
                         f'got {joints.shape}')
    body = y_up_to_z_up(joints[:, 0])
    if len(body) < tau:
        body = np.concatenate([body, np.repeat(body[-1:], tau - len(body), axis=0)])
    start = (len(body) - tau) // 2
    return body[start:start + tau]


def _batches(samples: Iterable[LabelledSkeleton], tau: int,
             batch_size: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """``(windows (b, tau, 25, 3), 0-based labels (b,))`` in batches of ``batch_size``."""
    windows: list[np.ndarray] = []
    labels: list[int] = []
    for sample in samples:
        windows.append(observed_window(sample.joints, tau))
        labels.append(sample.action - 1)
        if len(windows) == batch_size:
            yield np.stack(windows), np.array(labels)
            windows, labels = [], []
    if windows:
        yield np.stack(windows), np.array(labels)


def top1_accuracy(classifier: ActionClassifier, samples: Iterable[LabelledSkeleton], tau: int,
                  batch_size: int = 64) -> float:
    """Fraction of ``samples`` whose predicted class is ``action - 1``."""
    correct = total = 0
    for windows, labels in _batches(samples, tau, batch_size):
        predicted = np.asarray(classifier.classify(windows))
        if predicted.shape != labels.shape:
            raise ValueError(f'{classifier.name} returned shape {predicted.shape} for '
                             f'{len(labels)} windows; expected {labels.shape}')
        correct += int((predicted == labels).sum())
        total += len(labels)
    if total == 0:
        raise ValueError('no NTU samples to evaluate')
    return correct / total


def evaluate_ntu(classifier: ActionClassifier, data_dir: Path | str, tau: int,
                 protocols: Sequence[str] = PROTOCOLS) -> dict[str, float]:
    """Top-1 accuracy on the test half of each protocol for the ``*.skeleton`` files in a dir."""
    from ngc_ros.data.ntu import read_skeleton, split  # another layer's reader: import on use

    protocols = check_names(protocols, PROTOCOLS, 'NTU protocol')
    data_dir = Path(data_dir)
    paths = sorted(data_dir.glob('*.skeleton')) if data_dir.is_dir() else []
    if not paths:
        raise MissingMotionFileError(f'{data_dir}: no NTU *.skeleton files found')
    return {protocol: top1_accuracy(classifier, map(read_skeleton, split(paths, protocol)[1]), tau)
            for protocol in protocols}
