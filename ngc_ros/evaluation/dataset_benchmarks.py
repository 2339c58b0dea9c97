"""The benchmark ``evaluate --dataset`` runs on each dataset of the registry that has one.

The registry (:mod:`ngc_ros.data.datasets`) says what a dataset is (files, reader,
actions, old names); this table, in the layer that owns the protocols, says how a model is
scored on it. A dataset without an entry here has no benchmark (``evaluate`` does not offer
it); every entry is a dataset of the registry, under the same name and in its order.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ngc_ros.data import cmu_li, h36m
from ngc_ros.data.datasets import dataset, names
from ngc_ros.evaluation.cmu_recognition import evaluate_cmu_recognition
from ngc_ros.evaluation.h36m_recognition import evaluate_h36m_recognition
from ngc_ros.evaluation.motion import evaluate_cmu, evaluate_h36m
from ngc_ros.evaluation.published import published_rows, table_ii_rows
from ngc_ros.evaluation.recognition import evaluate_ntu


@dataclass(frozen=True)
class Evaluation:
    """The benchmark ``evaluate`` runs on a dataset.

    ``kind``: ``motion`` (fixed test sequences, error per action and horizon; ``protocol``
    is ``(predictor, data_dir, actions, target_length) -> MotionResults``),
    ``recognition`` (top-1 accuracy per split; ``protocol`` is
    ``(classifier, data_dir, tau) -> results``), ``tracker`` (a position model under
    tracker conditions, :mod:`ngc_ros.evaluation.tracker_benchmark`) or ``people`` (a
    position model on H3.6M's test subject and real sensors,
    :mod:`ngc_ros.evaluation.people_benchmark`).
    """

    kind: str
    files: str
    """The files the benchmark reads, under the dataset root DIR."""
    protocol: Callable[..., Any] | None = None
    horizon: str | None = None
    """motion: the default horizon, ``short`` or ``long``."""
    test_actions: Callable[[Path, str, tuple[str, ...]],
                           tuple[tuple[str, ...], tuple[str, ...]]] | None = None
    """motion: ``(data_dir, split, actions) -> (present, absent)`` actions of a split's
    files, where some may be missing."""
    published: Callable[..., Any] | None = None
    """motion: ``action -> {row: {ms: error}}`` of the paper's table, set beside ours."""
    recognition: Callable[..., Any] | None = None
    """motion: ``(runner, data_dir) -> RecognitionResults`` of a checkpoint on the test
    files (``evaluate --confusion``)."""
    splits: tuple[str, ...] = ('test',)
    """motion and people: the splits ``evaluate --split`` scores; beside ``test``,
    ``validation`` (the files training holds out), given to ``protocol`` and
    ``test_actions`` as ``split`` (people: H3.6M's validation subject for its test one)."""
    dense: bool = False
    """motion: whether ``protocol`` takes ``dense=True`` (``evaluate --dense``: every 10th
    sequence of every file instead of the published draws)."""

    def function(self, part: str = 'protocol') -> Callable[..., Any]:
        """The function of field ``part`` (protocol, published, recognition)."""
        function = getattr(self, part)
        if function is None:
            raise ValueError(f'this {self.kind} evaluation has no {part}')
        return function


#: Dataset name (of :data:`ngc_ros.data.datasets.DATASETS`, in its order) -> its benchmark.
BENCHMARKS: dict[str, Evaluation] = {
    'h36m': Evaluation('motion', 'DIR/S5/{action}_{1,2}.txt', evaluate_h36m, 'short',
                       h36m.available_actions, table_ii_rows, evaluate_h36m_recognition,
                       h36m.EVALUATION_SPLITS),
    'cmu-li': Evaluation('motion', 'DIR/test/{action}/{action}_N.txt', evaluate_cmu, 'long',
                         cmu_li.available_actions, published_rows, evaluate_cmu_recognition,
                         cmu_li.EVALUATION_SPLITS, dense=True),
    'cmu-li-positions': Evaluation('tracker', 'DIR/test/{action}/{action}_N.txt'),
    'h36m-cmu-positions': Evaluation(
        'people', 'DIR/h36m/S5/{action}_{1,2}.txt[.xz] (the test subject), '
        'DIR/real_sensors/ (real Kinect v2 and Azure Kinect recordings, where '
        "present) and, for the bounds' coverage, DIR/cmu_li/test/ (where present); "
        '--split validation: DIR/h36m/S11/ instead, without the bounds',
        splits=h36m.EVALUATION_SPLITS),
    'ntu': Evaluation('recognition', 'DIR/*.skeleton or DIR/nturgb+d_skeletons/*.skeleton '
                      '(the CS and CV test samples)', evaluate_ntu),
}
#: The datasets with a benchmark, in the registry's order (``evaluate --dataset``).
EVALUATED: tuple[str, ...] = names(BENCHMARKS)


def benchmark(name: str) -> Evaluation:
    """The benchmark of dataset ``name`` or of its alias; an unknown name is the registry's
    ``UnknownDatasetError``, a dataset without a benchmark a ``ValueError``."""
    entry = BENCHMARKS.get(dataset(name).name)
    if entry is None:
        raise ValueError(f'{name} has no benchmark; evaluated: {", ".join(EVALUATED)}')
    return entry

