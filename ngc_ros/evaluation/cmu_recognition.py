"""Action recognition of an exp-map checkpoint on the CMU (Li et al.) test files.

Per frame: every ``tau``-frame window of every test file (stride 1) is
labelled by the newest frame of its Viterbi path, as the node labels a live
stream. Per sequence: a whole test file gets the class with the largest sum of
log newest-frame probabilities over its windows (the evidence of all its
windows, not one of them). Test actions that the model has no class for
(e.g. washwindow, absent from the public training split) are listed, not
scored.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ngc_ros.data import cmu_li
from ngc_ros.data.taxonomy import label_of_classes

#: Windows per network call.
BATCH = 256


@dataclass(frozen=True)
class RecognitionResults:
    """Accuracies and the per-frame confusion matrix (rows = truth, columns = prediction)."""

    class_names: tuple[str, ...]
    frame_accuracy: float
    sequence_accuracy: float
    confusion: np.ndarray
    sequences: dict[str, str]          # test file -> predicted class
    unscored_actions: tuple[str, ...]
    #: Test files of scored actions that this copy of the data lacks (named, not scored).
    absent_files: tuple[str, ...] = ()

    def frame_accuracy_in(self, label_set: str) -> float:
        """Per-frame accuracy once truth and prediction are both published in ``label_set``
        (:func:`~ngc_ros.data.taxonomy.label_of_classes`): what the node's label gets right."""
        labels = label_of_classes(self.class_names, label_set)
        same = np.array([[truth == guess for guess in labels] for truth in labels])
        return float(self.confusion[same].sum() / max(int(self.confusion.sum()), 1))

    def record(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {'frame_accuracy': self.frame_accuracy,
                'frame_accuracy_controller': self.frame_accuracy_in('controller'),
                'sequence_accuracy': self.sequence_accuracy,
                'class_names': list(self.class_names), 'confusion': self.confusion.tolist(),
                'sequences': self.sequences, 'unscored_actions': list(self.unscored_actions),
                'absent_files': list(self.absent_files)}


def file_windows(frames: np.ndarray, tau: int) -> np.ndarray:
    """Every ``tau``-frame window of ``frames (T, D)`` as ``(T - tau + 1, tau, D / 3, 3)``."""
    count = len(frames) - tau + 1
    if count < 1:
        raise ValueError(f'a test file of {len(frames)} frames is shorter than tau={tau}')
    index = np.arange(count)[:, None] + np.arange(tau)[None, :]
    return frames[index].reshape(count, tau, -1, 3)


def scored_test_actions(data_dir: Path | str, class_names: tuple[str, ...]
                        ) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(scored, unscored)``: the test actions present that the model has a class for,
    and those it has none for; an error when there is nothing to score."""
    present, _ = cmu_li.available_actions(data_dir, 'test')
    scored = tuple(a for a in present if a in class_names)
    if not scored:
        raise ValueError(f'{data_dir}: no test files of the classes {", ".join(class_names)}')
    return scored, tuple(a for a in present if a not in class_names)


def score_recognition(runner: Any, files: dict[str, tuple[np.ndarray, int]],
                      class_names: tuple[str, ...],
                      unscored: tuple[str, ...] = ()) -> RecognitionResults:
    """Per-frame and per-sequence scores of ``files``: name -> (its windows, true class)."""
    confusion = np.zeros((len(class_names), len(class_names)), dtype=np.int64)
    sequences, correct_sequences = {}, 0
    for name, (windows, truth) in files.items():
        labels, log_evidence = [], np.zeros(len(class_names))
        for start in range(0, len(windows), BATCH):
            result = runner.infer(windows[start:start + BATCH])
            labels.append(result.label_path[:, -1])
            log_evidence += np.log(np.maximum(result.scores, 1e-30)).sum(axis=0)
        np.add.at(confusion[truth], np.concatenate(labels), 1)
        predicted = int(np.argmax(log_evidence))
        sequences[name] = class_names[predicted]
        correct_sequences += predicted == truth
    return RecognitionResults(class_names, float(np.trace(confusion) / confusion.sum()),
                              correct_sequences / len(files), confusion, sequences, unscored)


def evaluate_cmu_recognition(runner: Any, data_dir: Path | str) -> RecognitionResults:
    """Score an exp-map ``runner`` (a :class:`~ngc_ros.model.runner.ModelRunner`) on every
    test file whose action it has a class for."""
    meta = runner.meta
    if meta.representation != 'expmap' or meta.config.num_joints * 3 != cmu_li.VALUES_PER_FRAME:
        raise ValueError(f'recognition on CMU needs a model trained on its exp-maps; this one '
                         f'is {meta.layout} ({meta.representation})')
    classes = tuple(meta.class_names)
    scored, unscored = scored_test_actions(data_dir, classes)
    recordings = cmu_li.load_cmu_li(data_dir, 'test', scored)
    files = {f'{action}_{number}': (file_windows(frames, meta.tau), classes.index(action))
             for (action, number), frames in recordings.items()}
    return score_recognition(runner, files, classes, unscored)


def plot_confusion(results: RecognitionResults, path: Path | str, title: str) -> None:
    """PNG of the per-frame confusion matrix, each row normalised to the truth's frames."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    counts = results.confusion
    rows = np.flatnonzero(counts.sum(axis=1))
    shares = counts[rows] / counts[rows].sum(axis=1, keepdims=True)
    fig, ax = plt.subplots(figsize=(1.1 * len(results.class_names) + 2, 0.8 * len(rows) + 2))
    ax.imshow(shares, cmap='Blues', vmin=0.0, vmax=1.0)
    for i, row in enumerate(shares):
        for j, share in enumerate(row):
            ax.text(j, i, f'{share:.2f}', ha='center', va='center', fontsize=8,
                    color='white' if share > 0.5 else 'black')
    ax.set_xticks(range(len(results.class_names)), results.class_names, rotation=45,
                  ha='right')
    ax.set_yticks(range(len(rows)), [results.class_names[r] for r in rows])
    ax.set_xlabel('predicted (newest frame of the Viterbi path)')
    ax.set_ylabel('true action')
    ax.set_title(f'{title}\nper frame {results.frame_accuracy:.3f}, '
                 f'per sequence {results.sequence_accuracy:.3f}', fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
