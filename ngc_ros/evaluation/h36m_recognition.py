"""Action recognition of an exp-map checkpoint on Human3.6M's test subject (S5).

The same scoring as on CMU (:func:`~ngc_ros.evaluation.cmu_recognition.score_recognition`):
per frame, every ``tau``-frame window of every S5 file at 25 fps, labelled by the newest
frame of its Viterbi path; per sequence, each file (``S5/walking_1`` ...) gets the class
with the largest summed log newest-frame probability. The paper trains recognition
jointly with prediction, so Table IV's H3.6M column is read with these accuracies
beside it. Actions without any S5 file here (``../shared/data/h36m``: discussion,
waiting) are listed, not scored, and so are the absent files of the others
(``directions_1``, ``sittingdown_1``).
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from ngc_ros.data import h36m
from ngc_ros.evaluation.cmu_recognition import RecognitionResults, file_windows, score_recognition


def evaluate_h36m_recognition(runner: Any, data_dir: Path | str) -> RecognitionResults:
    """Score an exp-map ``runner`` trained on H3.6M's 99 values per frame on every S5 file
    of its classes that is present."""
    meta = runner.meta
    if meta.representation != 'expmap' or meta.config.num_joints * 3 != h36m.VALUES_PER_FRAME:
        raise ValueError(f'recognition on H3.6M needs a model trained on its exp-maps; this '
                         f'one is {meta.layout} ({meta.representation})')
    classes = tuple(meta.class_names)
    known = tuple(a for a in h36m.ACTIONS if a in classes)
    if not known:
        raise ValueError(f'none of the classes {", ".join(classes)} is a H3.6M action')
    missing: list[str] = []
    recordings = h36m.load_h36m(data_dir, [h36m.TEST_SUBJECT], known, missing=missing)
    files = {f'S{subject}/{action}_{sub}': (file_windows(frames, meta.tau),
                                            classes.index(action))
             for (subject, action, sub), frames in sorted(recordings.items())}
    scored = {action for _, action, _ in recordings}
    unscored = tuple(a for a in h36m.ACTIONS if a not in scored)
    results = score_recognition(runner, files, classes, unscored)
    return replace(results, absent_files=tuple(m for m in missing
                                               if m.split('/')[1].rsplit('_', 1)[0] in scored))
