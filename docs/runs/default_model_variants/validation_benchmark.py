"""The tracker benchmark on the validation files, one line per checkpoint.

Run from the repository root: ``.venv/bin/python docs/runs/default_model_variants/
validation_benchmark.py CHECKPOINT...``. The validation files are the highest-numbered
training file of every action (``cmu_li.validation_numbers``), which training never
reads; for every condition the line gives the largest difference over the horizons (mm),
NGC minus zero velocity and NGC minus constant velocity, and the horizon index of the
latter.
"""
import sys

import numpy as np

from ngc_ros.data import cmu_li
from ngc_ros.data.tracker_views import recorded_clips
from ngc_ros.evaluation.tracker_benchmark import evaluate_conditions
from ngc_ros.model.runner import ModelRunner

DATA = '../shared/data/cmu_li'


def main(paths: list[str]) -> None:
    """Print one line of worst differences per checkpoint."""
    present, _ = cmu_li.available_actions(DATA, 'train')
    for path in paths:
        runner = ModelRunner.from_checkpoint(path)
        clips = recorded_clips(DATA, 'train', present, tuple(runner.meta.class_names))
        held = cmu_li.validation_numbers(clips)
        validation = [c for (a, n), c in clips.items() if held.get(a) == n]
        cells = []
        for result in evaluate_conditions(runner, {'validation files': validation}):
            ngc, zero, constant = (1000 * np.asarray(result.errors[k])
                                   for k in ('NGC', 'zero-velocity', 'constant-velocity'))
            cells.append(f'{result.condition}:ZV{np.max(ngc - zero):+.1f}'
                         f'/CV{np.max(ngc - constant):+.1f}@{np.argmax(ngc - constant)}')
        print(path.split('/')[-1], ' '.join(cells), flush=True)


if __name__ == '__main__':
    main(sys.argv[1:])
