"""Tracker benchmark on the validation files (train split, highest-numbered file per action)."""
import sys
import numpy as np
from ngc_ros.data import cmu_li
from ngc_ros.evaluation.tracker_benchmark import evaluate_conditions
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.cmu_positions import recorded_clips

DATA = '../shared/data/cmu_li'
present, _ = cmu_li.available_actions(DATA, 'train')
for path in sys.argv[1:]:
    runner = ModelRunner.from_checkpoint(path)
    clips = recorded_clips(DATA, 'train', present, tuple(runner.meta.class_names))
    held = cmu_li.validation_numbers(clips)
    val = [c for (a, n), c in clips.items() if held.get(a) == n]
    out = []
    for r in evaluate_conditions(runner, {'validation files': val}):
        n, z, c = (np.asarray(r.errors[k]) * 1000 for k in ('NGC', 'zero-velocity', 'constant-velocity'))
        out.append(f'{r.condition}:ZV{np.max(n - z):+.1f}/CV{np.max(n - c):+.1f}@{np.argmax(n - c)}')
    print(path.split('/')[-1], ' '.join(out), flush=True)
