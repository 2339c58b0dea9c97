"""A position model (the node's kind) against the baselines on unseen real motion.

Sources: the CMU test files of Li et al. (forward kinematics, 120 Hz, NTU-25)
and the real CMU clips beside the repository (BVH, ASF/AMC), none of which a
default-model run trains on. Each source is scored as the node would see it
under every condition of :data:`~ngc_ros.data.tracker_views.CONDITIONS`:
clean, through a 30 Hz tracker with noise, slowed down, both, and a person
standing still. The error is the mean per-joint position error in the body
frame (mm) at every predicted frame, for the model and the zero- and
constant-velocity baselines on the same windows. Recognition (per frame and
per test file, with a confusion matrix) is scored on the clean test files.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ngc_ros.data import cmu_li
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.taxonomy import taxonomy_class
from ngc_ros.data.tracker_views import (
    CONDITIONS,
    STILL,
    TrackerConditions,
    condition_clips,
    recorded_clips,
    windows_of,
)
from ngc_ros.evaluation.cmu_recognition import (
    RecognitionResults,
    score_recognition,
    scored_test_actions,
)
from ngc_ros.evaluation.heldout import compare_on_windows

SEED = 2024


@dataclass(frozen=True)
class ConditionResult:
    """Per-horizon mean joint errors (metres) of each predictor on one source and condition."""

    source: str
    condition: str
    windows: int
    errors: dict[str, np.ndarray]


def unseen_sources(data_dir: Path | str, clips_dir: Path | str | None,
                 class_names: tuple[str, ...]) -> dict[str, list[LabelledClip]]:
    """The unseen recordings: every CMU test file, and the real clips if ``clips_dir`` is given.

    Labels index ``class_names`` followed by the test actions it lacks (motion scoring
    does not read them).
    """
    present, _ = cmu_li.available_actions(data_dir, 'test')
    names = tuple(dict.fromkeys((*class_names, *present)))
    sources = {'CMU test files': list(recorded_clips(data_dir, 'test', present, names).values())}
    if clips_dir is not None:
        from ngc_ros.data.cmu_clips import load_clips
        sources['real CMU clips'] = [
            LabelledClip(c.positions, np.zeros(len(c.positions), np.int64), c.fps,
                         c.source.name) for c in load_clips(clips_dir, target_layout='ntu-25')]
    return sources


#: The conditions of the CMU tables (the default model's goals since its first version).
CMU_CONDITIONS = ('clean', 'tracker', 'slow', 'slow+tracker', 'still')


def evaluate_conditions(runner: Any, sources: dict[str, list[LabelledClip]],
                        conditions: TrackerConditions = TrackerConditions(),
                        stride: int = 2, names: tuple[str, ...] = CMU_CONDITIONS
                        ) -> list[ConditionResult]:
    """Model and baselines on every source under every named condition (of
    :data:`~ngc_ros.data.tracker_views.CONDITIONS`)."""
    meta = runner.meta
    still = meta.class_names.index(STILL) if STILL in meta.class_names else 0
    unknown = set(names) - set(CONDITIONS)
    if unknown:
        raise ValueError(f'unknown conditions {sorted(unknown)}; known: {", ".join(CONDITIONS)}')
    results = []
    for source, clips in sources.items():
        for condition in names:
            views = condition_clips(clips, condition, meta.frame_period_s, conditions, still,
                                    SEED)
            windows = windows_of(views, meta.tau, meta.horizon, meta.frame_period_s, stride)
            results.append(ConditionResult(source, condition, len(windows),
                                           compare_on_windows('NGC', runner.predict, windows)))
    return results


def recognition_on_test_files(runner: Any, data_dir: Path | str) -> RecognitionResults:
    """Per-frame and per-file recognition on the clean test files of the model's classes
    (a test action counts as the class its checkpoint's taxonomy puts it in)."""
    meta = runner.meta
    classes = tuple(meta.class_names)
    present, _ = cmu_li.available_actions(data_dir, 'test')
    truth = {action: taxonomy_class(action, meta.taxonomy) if meta.taxonomy else action
             for action in present}
    scored = tuple(a for a in present if truth[a] in classes)
    if not scored:
        scored_test_actions(data_dir, classes)    # raises: nothing of these classes
    unscored = tuple(a for a in present if a not in scored)
    files = {f'{action}_{number}': (windows_of([clip], meta.tau, 0, meta.frame_period_s,
                                               1).observed, classes.index(truth[action]))
             for (action, number), clip in recorded_clips(data_dir, 'test', scored,
                                                          present).items()}
    return score_recognition(runner, files, classes, unscored)


def format_conditions(results: list[ConditionResult], period_s: float) -> str:
    """Markdown: one table per source, rows = condition x predictor, columns = horizons (mm)."""
    horizon = len(results[0].errors['NGC'])
    ms = [int(round((k + 1) * period_s * 1000)) for k in range(horizon)]
    header = '| condition | predictor | ' + ' | '.join(f'{m} ms' for m in ms) + ' |'
    rule = '|---|---|' + '---:|' * horizon
    sections = []
    for source in dict.fromkeys(r.source for r in results):
        lines = [f'### {source}', '', header, rule]
        for result in (r for r in results if r.source == source):
            best = np.min(np.stack(list(result.errors.values())), axis=0)
            for name, errors in result.errors.items():
                cells = [f'**{1000 * e:.1f}**' if e == b else f'{1000 * e:.1f}'
                         for e, b in zip(errors, best, strict=True)]
                lines.append(f'| {result.condition} ({result.windows} windows) | {name} | '
                             + ' | '.join(cells) + ' |')
        sections.append('\n'.join(lines))
    return '\n\n'.join(sections) + '\n'
