"""``evaluate``: score a checkpoint or a baseline with the paper's benchmark protocols.

Motion prediction (H3.6M, CMU) reports the mean angle error in Euler space or
the mean per-joint position error at 80-1000 ms; recognition (NTU RGB+D)
reports top-1 accuracy on the cross-subject and cross-view test splits. The
table is printed in the paper's layout; ``--json`` also writes the numbers.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ngc_ros.data import cmu_li, h36m
from ngc_ros.evaluation.checkpoint import CheckpointClassifier, CheckpointPredictor, load_runner
from ngc_ros.evaluation.motion import METRICS, evaluate_cmu, evaluate_h36m
from ngc_ros.evaluation.predictors import BASELINES, MotionPredictor
from ngc_ros.evaluation.recognition import evaluate_ntu
from ngc_ros.evaluation.report import (
    accuracy_record,
    format_accuracy_table,
    format_motion_table,
    motion_record,
)
from ngc_ros.evaluation.sequences import TARGET_LENGTHS

#: Dataset -> (known actions, default horizon, evaluation function).
_MOTION_DATASETS = {
    'h36m': (h36m.ACTIONS, 'short', evaluate_h36m),
    'cmu': (cmu_li.ACTIONS, 'long', evaluate_cmu),
}

_EPILOG = f"""\
data layouts:
  h36m  DIR/S5/{{action}}_{{1,2}}.txt  (Martinez et al.'s exp-map release, 99 values/frame)
  cmu   DIR/test/{{action}}/{{action}}_N.txt  (Li et al.'s CMU release, 117 values/frame)
  ntu   DIR/*.skeleton  (NTU RGB+D 60 skeleton files)

models: a checkpoint file, or a baseline: {', '.join(BASELINES)} (motion only).
metrics: {'; '.join(f'{k} = {v}' for k, v in METRICS.items())}.

examples:
  evaluate --dataset h36m --data-dir data/h3.6m/dataset --model zero-velocity
  evaluate --dataset cmu --data-dir data/cmu_mocap --model ngc.pt --json cmu.json
"""


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of ``evaluate``."""
    parser = argparse.ArgumentParser(
        prog='evaluate', description=__doc__.split('\n\n')[0].replace('``', ''),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--dataset', required=True, choices=('h36m', 'cmu', 'ntu'))
    parser.add_argument('--data-dir', required=True, type=Path, metavar='DIR',
                        help='dataset root (see "data layouts" below)')
    parser.add_argument('--model', required=True, metavar='MODEL',
                        help='checkpoint path, or zero-velocity / constant-velocity')
    parser.add_argument('--actions', metavar='A,B',
                        help='comma-separated actions to evaluate (default: all; motion only)')
    parser.add_argument('--horizon', choices=tuple(TARGET_LENGTHS),
                        help='short = 10 frames (80-400 ms), long = 25 frames (80-1000 ms); '
                             'default: short for h36m, long for cmu')
    parser.add_argument('--metric', choices=tuple(METRICS), default='euler',
                        help='error written to the table and JSON (default: euler, the '
                             "paper's MAE)")
    parser.add_argument('--json', type=Path, metavar='OUT', help='also write the results here')
    return parser


def _motion_predictor(model: str) -> MotionPredictor:
    """A baseline by name, else the checkpoint at that path."""
    if model in BASELINES:
        return BASELINES[model]()
    return CheckpointPredictor(load_runner(_checkpoint_path(model)), Path(model).stem)


def _checkpoint_path(model: str) -> Path:
    """``model`` as an existing checkpoint file, or a ValueError saying what was expected."""
    path = Path(model)
    if not path.is_file():
        raise ValueError(f'--model {model!r} is neither a baseline ({", ".join(BASELINES)}) '
                         'nor an existing checkpoint file')
    return path


def _run_motion(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """Evaluate a motion dataset; return the printed table and the JSON record."""
    known, default_horizon, evaluate = _MOTION_DATASETS[args.dataset]
    actions = known if args.actions is None else tuple(
        a.strip() for a in args.actions.split(',') if a.strip())
    target_length = TARGET_LENGTHS[args.horizon or default_horizon]
    results = evaluate(_motion_predictor(args.model), args.data_dir, actions, target_length)
    title = f'{args.dataset}: {METRICS[args.metric]}'
    table = format_motion_table([(results.model, results.table(args.metric))],
                                results.horizons_ms)
    return f'{title}\n\n{table}', motion_record(results, args.metric)


def _run_ntu(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """Evaluate NTU recognition; return the printed table and the JSON record."""
    if args.actions is not None or args.horizon is not None:
        raise ValueError('--actions and --horizon apply to h36m and cmu only')
    if args.model in BASELINES:
        raise ValueError(f'{args.model} predicts motion only; NTU recognition needs a checkpoint')
    classifier = CheckpointClassifier(load_runner(_checkpoint_path(args.model)),
                                      Path(args.model).stem)
    accuracies = evaluate_ntu(classifier, args.data_dir, classifier.tau)
    table = format_accuracy_table([(classifier.name, accuracies)])
    return f'ntu: top-1 accuracy\n\n{table}', accuracy_record(classifier.name, accuracies)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one evaluation; 0 on success, 2 (message on stderr) for bad input."""
    args = build_parser().parse_args(argv)
    run = _run_ntu if args.dataset == 'ntu' else _run_motion
    try:
        table, record = run(args)
        if args.json is not None:
            args.json.write_text(json.dumps(record, indent=2) + '\n')
    except (ValueError, OSError) as error:
        print(f'evaluate: error: {error}', file=sys.stderr)
        return 2
    print(table)
    return 0


if __name__ == '__main__':
    sys.exit(main())
