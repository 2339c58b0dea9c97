"""H3.6M and CMU motion-prediction benchmarks: predictor in, per-action errors out.

Each action's fixed test sequences (:mod:`ngc_ros.evaluation.sequences`) are
predicted from their 50 observed frames and scored with both measures of
:mod:`ngc_ros.evaluation.metrics` at the horizons the target length covers.
"""
from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ngc_ros.data import cmu_li, h36m
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON, ExpmapSkeleton
from ngc_ros.evaluation.metrics import (
    PredictionShapeError,
    euler_angle_error,
    mean_joint_position_error,
)
from ngc_ros.evaluation.predictors import MotionPredictor
from ngc_ros.evaluation.sequences import (
    EvaluationSequences,
    cmu_dense_sequences,
    cmu_sequences,
    h36m_dense_sequences,
    h36m_sequences,
    horizon_frame,
    horizons_within,
)

#: Metric key -> what the number means (used in reports).
METRICS = {
    'euler': 'mean angle error in Euler space (rad)',
    'mpjpe': 'mean per-joint position error (skeleton units: mm for H3.6M)',
}

#: Per action, per horizon (ms): the error.
ErrorTable = dict[str, dict[int, float]]
#: Per action, per sequence (in the protocol's order), per horizon (ms): the error.
SequenceTable = dict[str, list[dict[int, float]]]


@dataclass(frozen=True)
class MotionResults:
    """Both error measures of one predictor on one dataset's actions."""

    dataset: str
    model: str
    horizons_ms: tuple[int, ...]
    errors: dict[str, ErrorTable]
    #: Per metric, each sequence's errors, whose mean over sequences is ``errors``:
    #: one outlier (e.g. an angle through gimbal lock) can carry an action's mean.
    sequence_errors: dict[str, SequenceTable] = field(default_factory=dict)
    #: Per action, where each sequence comes from: (recording key, first observed frame).
    origins: dict[str, tuple[tuple[Hashable, int], ...]] = field(default_factory=dict)

    def table(self, metric: str) -> ErrorTable:
        """Per-action errors of one metric (a key of :data:`METRICS`)."""
        if metric not in self.errors:
            raise ValueError(f'unknown metric {metric!r}; known: {", ".join(self.errors)}')
        return self.errors[metric]

    def average(self, metric: str) -> dict[int, float]:
        """Mean over actions, per horizon."""
        return mean_over_actions(self.table(metric), self.horizons_ms)


def mean_over_actions(table: ErrorTable, horizons_ms: Iterable[int]) -> dict[int, float]:
    """Per horizon, the mean of the actions' errors (the paper's "average" column)."""
    return {ms: float(np.mean([row[ms] for row in table.values()])) for ms in horizons_ms}


def evaluate_sequences(predictor: MotionPredictor,
                       sequences: Mapping[str, EvaluationSequences],
                       skeleton: ExpmapSkeleton, dataset: str) -> MotionResults:
    """Predict and score every action's sequences (all with the same target length)."""
    if not sequences:
        raise ValueError('no actions to evaluate')
    target_length = next(iter(sequences.values())).target.shape[1]
    horizons = horizons_within(target_length)
    errors: dict[str, ErrorTable] = {metric: {} for metric in METRICS}
    per_sequence: dict[str, SequenceTable] = {metric: {} for metric in METRICS}
    for action, seqs in sequences.items():
        predicted = np.asarray(predictor.predict(seqs.observed, target_length))
        if predicted.shape != seqs.target.shape:
            raise PredictionShapeError(
                f'{predictor.name} returned shape {predicted.shape} for {action}; expected '
                f'{seqs.target.shape} (sequences, frames, values per frame)')
        curves = {'euler': euler_angle_error(predicted, seqs.target),
                  'mpjpe': mean_joint_position_error(predicted, seqs.target, skeleton)}
        for metric, curve in curves.items():
            mean = curve.mean(axis=0)
            errors[metric][action] = {ms: float(mean[horizon_frame(ms)]) for ms in horizons}
            per_sequence[metric][action] = [{ms: float(row[horizon_frame(ms)])
                                             for ms in horizons} for row in curve]
    return MotionResults(dataset, predictor.name, horizons, errors, per_sequence,
                         {action: seqs.origins for action, seqs in sequences.items()})


def evaluate_h36m(predictor: MotionPredictor, data_dir: Path | str,
                  actions: Iterable[str] = h36m.ACTIONS, target_length: int = 10,
                  split: str = 'test') -> MotionResults:
    """Martinez et al.'s protocol: subject 5, eight sequences per action.

    ``split='validation'``: the subject training holds out (S11) instead, every 10th
    sequence of every file present (:func:`h36m_dense_sequences`; this copy lacks
    ``S11/sittingdown_1``, which the eight draws need), to choose settings and epochs
    without looking at S5; not comparable with the published tables.
    """
    actions = tuple(actions)
    if split == 'test':
        recordings = h36m.load_h36m(data_dir, [h36m.TEST_SUBJECT], actions)
        sequences = {a: h36m_sequences(recordings, a, target_length) for a in actions}
        return evaluate_sequences(predictor, sequences, H36M_SKELETON, 'h36m')
    if split != h36m.VALIDATION:
        raise ValueError(f'unknown H3.6M split {split!r}; known: test, {h36m.VALIDATION}')
    recordings = h36m.load_h36m(data_dir, [h36m.VALIDATION_SUBJECT], actions, missing=[])
    sequences = {a: h36m_dense_sequences(recordings, a, target_length) for a in actions}
    return evaluate_sequences(predictor, sequences, H36M_SKELETON,
                              f'h36m (S{h36m.VALIDATION_SUBJECT}, dense)')


def evaluate_cmu(predictor: MotionPredictor, data_dir: Path | str,
                 actions: Iterable[str] = cmu_li.ACTIONS, target_length: int = 25,
                 split: str = 'test', dense: bool = False) -> MotionResults:
    """Mao et al.'s protocol on Li et al.'s test files: eight sequences per file.

    ``split='validation'``: the same protocol on the training files training holds out
    (one per action), to choose settings without looking at the test files. ``dense``:
    every 10th sequence of every file instead (:func:`cmu_dense_sequences`; not the
    published protocol).
    """
    actions = tuple(actions)
    recordings = cmu_li.load_cmu_li(data_dir, split, actions)
    cut = cmu_dense_sequences if dense else cmu_sequences
    sequences = {a: cut(recordings, a, target_length) for a in actions}
    return evaluate_sequences(predictor, sequences, CMU_LI_SKELETON,
                              'cmu (dense)' if dense else 'cmu')

