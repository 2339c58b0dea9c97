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

from ngc_ros.data import h36m
from ngc_ros.data.datasets import DATASETS, dataset, dataset_choice
from ngc_ros.evaluation.checkpoint import CheckpointClassifier, CheckpointPredictor, load_runner
from ngc_ros.evaluation.cmu_recognition import plot_confusion
from ngc_ros.evaluation.dataset_benchmarks import BENCHMARKS, EVALUATED, Evaluation, benchmark
from ngc_ros.evaluation.motion import METRICS
from ngc_ros.evaluation.predictors import BASELINES, MotionPredictor
from ngc_ros.evaluation.published import AVERAGE
from ngc_ros.evaluation.report import (
    accuracy_record,
    format_accuracy_table,
    format_markdown_comparison,
    format_motion_table,
    motion_record,
    ratio_lines,
)
from ngc_ros.evaluation.sequences import TARGET_LENGTHS
from ngc_ros.model.device_names import DEVICE_HELP, device_name

#: Every split some benchmark scores (``--split``), test first.
_SPLITS = tuple(dict.fromkeys(split for name in EVALUATED
                              for split in BENCHMARKS[name].splits))

_EPILOG = f"""\
datasets (the files each benchmark reads):
{''.join(f'  {n:17} {BENCHMARKS[n].files}{chr(10)}{"":20}{DATASETS[n].title}{chr(10)}'
        for n in EVALUATED)}
models: a checkpoint file, or a baseline: {', '.join(BASELINES)} (motion only).
metrics: {'; '.join(f'{k} = {v}' for k, v in METRICS.items())}.

examples:
  evaluate --dataset h36m --data-dir data/h3.6m/dataset --model zero-velocity
  evaluate --dataset cmu-li --data-dir data/cmu_mocap --model ngc.pt --json cmu.json
"""


def _evaluation(args: argparse.Namespace) -> Evaluation:
    """The benchmark of the chosen dataset (every ``--dataset`` choice has one)."""
    return benchmark(args.dataset)


def build_parser() -> argparse.ArgumentParser:
    """The command-line interface of ``evaluate``."""
    parser = argparse.ArgumentParser(
        prog='evaluate', description=__doc__.split('\n\n')[0].replace('``', ''),
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--dataset', required=True,
                        **dataset_choice('evaluate', '--dataset', among=BENCHMARKS),
                        help='cmu-li-positions: a position model (the node\'s kind, e.g. the '
                             'embedded default) on the CMU test files and --clips-dir, clean, '
                             'through a noisy tracker, slowed and still')
    parser.add_argument('--clips-dir', type=Path, metavar='DIR',
                        help='cmu-li-positions: also score the real CMU clips (.bvh, '
                             '.asf/.amc) here')
    parser.add_argument('--data-dir', required=True, type=Path, metavar='DIR',
                        help='dataset root (see "datasets" below)')
    parser.add_argument('--model', required=True, metavar='MODEL', nargs='+',
                        help='checkpoint path(s), or zero-velocity / constant-velocity; '
                             'several models are scored side by side (motion only)')
    parser.add_argument('--actions', metavar='A,B',
                        help='comma-separated actions to evaluate (default: all; motion only)')
    parser.add_argument('--horizon', choices=tuple(TARGET_LENGTHS),
                        help='short = 10 frames (80-400 ms), long = 25 frames (80-1000 ms); '
                             'default: ' + ', '.join(
                                 f'{BENCHMARKS[n].horizon} for {n}' for n in EVALUATED
                                 if BENCHMARKS[n].horizon))
    parser.add_argument('--metric', choices=tuple(METRICS), default='euler',
                        help='error written to the table and JSON (default: euler, the '
                             "paper's MAE)")
    parser.add_argument('--split', choices=_SPLITS, default='test',
                        help='cmu-li: validation = the same protocol on the training files '
                             'that training holds out (one per action); h36m: validation = '
                             'the held-out subject S11, every 10th sequence of every file; '
                             'h36m-cmu-positions: validation = the people benchmark on S11 '
                             'instead of S5, without the bounds; to compare settings '
                             'without the test files (default: test)')
    parser.add_argument('--dense', action='store_true',
                        help='cmu-li: every 10th sequence of every file instead of the '
                             "literature's eight per file (not the published protocol: "
                             'its numbers are not comparable with the tables, but tell '
                             'settings apart that eight draws cannot)')
    parser.add_argument('--device', type=device_name, default='cpu', metavar='DEVICE',
                        help=f'where the checkpoints run: {DEVICE_HELP} (default cpu)')
    parser.add_argument('--json', type=Path, metavar='OUT', help='also write the results here')
    parser.add_argument('--markdown', type=Path, metavar='OUT',
                        help="motion: also write markdown tables here, with the paper's "
                             'published rows beside the measured ones (cmu-li: Table III; h36m: '
                             "Table II, Table IV's λ = 0.4 beside the average)")
    parser.add_argument('--confusion', type=Path, metavar='PNG',
                        help='cmu-li, h36m: also score action recognition of the first '
                             'checkpoint on the test files (per frame, per sequence) and plot its '
                             'confusion matrix here')
    parser.add_argument('--coverage-plot', type=Path, metavar='PNG',
                        help="h36m-cmu-positions: plot the bounds' coverage against the "
                             'horizon (offline radii and online) per data set here')
    return parser


def _motion_predictor(model: str, device: str) -> MotionPredictor:
    """A baseline by name, else the checkpoint at that path, run on ``device``."""
    if model in BASELINES:
        return BASELINES[model]()
    return CheckpointPredictor(load_runner(_checkpoint_path(model), device), Path(model).stem)


def _checkpoint_path(model: str) -> Path:
    """``model`` as an existing checkpoint file, or a ValueError saying what was expected."""
    path = Path(model)
    if not path.is_file():
        raise ValueError(f'--model {model!r} is neither a baseline ({", ".join(BASELINES)}) '
                         'nor an existing checkpoint file')
    return path


def _motion_actions(args: argparse.Namespace) -> tuple[str, ...]:
    """The requested actions, or every one the split has files of (skipped ones are
    reported)."""
    known, discover = dataset(args.dataset).actions, _evaluation(args).test_actions
    if args.actions is not None:
        return tuple(a.strip() for a in args.actions.split(',') if a.strip())
    if discover is None:
        return known
    present, absent = discover(args.data_dir, args.split, known)
    if absent:
        print(f'evaluate: skipped (no {args.split} files in {args.data_dir}): '
              f'{", ".join(absent)}', file=sys.stderr)
    if not present:
        raise ValueError(f'{args.data_dir}: no {args.dataset} {args.split} files (expected '
                         f'{_evaluation(args).files})')
    return present


def _protocol_options(args: argparse.Namespace) -> dict[str, Any]:
    """The protocol's keywords: ``split`` (`_split`) and ``dense`` where asked for."""
    options: dict[str, Any] = dict(_split(args))
    if args.dense:
        if not _evaluation(args).dense:
            dense = [n for n in EVALUATED if BENCHMARKS[n].dense]
            raise ValueError(f'--dense applies to --dataset {" or ".join(dense)}')
        if args.confusion is not None or args.markdown is not None:
            raise ValueError('--markdown and --confusion set the published protocol beside '
                             'the paper, not --dense')
        options['dense'] = True
    return options


def _split(args: argparse.Namespace) -> dict[str, str]:
    """The ``split`` keyword for the protocol: none for the test split, which all have."""
    if args.split == 'test':
        return {}
    if args.split not in _evaluation(args).splits:
        with_split = [n for n in EVALUATED if args.split in BENCHMARKS[n].splits]
        raise ValueError(f'--split {args.split} applies to --dataset {" or ".join(with_split)}')
    if args.confusion is not None or args.markdown is not None:
        raise ValueError(f'--confusion and --markdown score the test files, not --split '
                         f'{args.split}')
    return {'split': args.split}


def _run_motion(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """Evaluate a motion dataset; return the printed table and the JSON record."""
    evaluation = _evaluation(args)
    evaluate = evaluation.function()
    predictors = [_motion_predictor(model, args.device) for model in args.model]
    _split(args)    # a split this dataset lacks: refused before any file is read
    _warn_if_refit(args, predictors)
    actions = _motion_actions(args)
    target_length = TARGET_LENGTHS[args.horizon or evaluation.horizon]
    options = _protocol_options(args)
    results = [evaluate(predictor, args.data_dir, actions, target_length, **options)
               for predictor in predictors]
    scored = (args.dataset if args.split == 'test'
              else f'{args.dataset} --split {args.split} ({results[0].dataset})')
    title = f'{scored}: {METRICS[args.metric]}' + (
        ', every 10th sequence of every file (--dense: not the published protocol)'
        if args.dense else '')
    table = format_motion_table([(r.model, r.table(args.metric)) for r in results],
                                results[0].horizons_ms)
    if args.markdown is not None:
        published_rows = (evaluation.function('published')
                          if evaluation.published and args.metric == 'euler' else None)
        published = ({a: published_rows(a) for a in (*actions, AVERAGE)}
                     if published_rows else {})
        args.markdown.write_text(format_markdown_comparison(results, args.metric, published))
        ratios = ratio_lines(results, args.metric, published.get(AVERAGE, {}))
    else:
        ratios = []
    records = [motion_record(r, args.metric) for r in results]
    record = records[0] if len(records) == 1 else {'runs': records}
    record['split'] = args.split
    record['dense'] = bool(args.dense)
    text = f'{title}\n\n{table}' + ''.join(f'\n{line}' for line in ratios)
    if args.confusion is not None:
        recognition, summary = _run_recognition(args, evaluation)
        record['recognition'] = recognition
        text += '\n\n' + summary
    return text, record


def _warn_if_refit(args: argparse.Namespace, predictors: Sequence[MotionPredictor]) -> None:
    """Say so when a checkpoint scored off the test split was trained on that split."""
    if args.split == 'test':
        return
    for predictor in predictors:
        if isinstance(predictor, CheckpointPredictor) and predictor.runner.meta.training.get(
                'refit'):
            print(f'evaluate: warning: {predictor.name} was refit on the held-out training '
                  f'files (train --refit): its --split {args.split} numbers measure data it '
                  'trained on', file=sys.stderr)


def _run_recognition(args: argparse.Namespace, evaluation: Evaluation
                     ) -> tuple[dict[str, Any], str]:
    """Recognition of the first checkpoint on the test files, with the confusion PNG."""
    if evaluation.recognition is None:
        with_recognition = [n for n in EVALUATED if BENCHMARKS[n].recognition]
        raise ValueError(f'--confusion applies to --dataset {" or ".join(with_recognition)}')
    checkpoints = [m for m in args.model if m not in BASELINES]
    if not checkpoints:
        raise ValueError('--confusion needs a checkpoint among --model')
    name = Path(checkpoints[0]).stem
    results = evaluation.function('recognition')(
        load_runner(_checkpoint_path(checkpoints[0]), args.device), args.data_dir)
    plot_confusion(results, args.confusion, f'{name} on the {args.dataset} test files')
    files = ', '.join(f'{f} -> {c}' for f, c in results.sequences.items())
    unscored = (f'; not scored (no class of the model, or no test file here): '
                f'{", ".join(results.unscored_actions)}'
                if results.unscored_actions else '')
    if results.absent_files:
        unscored += f'; absent files: {", ".join(results.absent_files)}'
    summary = (f'recognition of {name}: per frame {results.frame_accuracy:.3f}, per sequence '
               f'{results.sequence_accuracy:.3f} ({files}){unscored}; confusion matrix '
               f'{args.confusion}')
    return results.record(), summary


def _run_ntu(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """Evaluate NTU recognition; return the printed table and the JSON record."""
    if args.actions is not None or args.horizon is not None or args.markdown is not None:
        raise ValueError('--actions, --horizon and --markdown apply to motion datasets only')
    if len(args.model) != 1:
        raise ValueError('ntu: give one checkpoint')
    (model,) = args.model
    if model in BASELINES:
        raise ValueError(f'{model} predicts motion only; NTU recognition needs a checkpoint')
    classifier = CheckpointClassifier(load_runner(_checkpoint_path(model), args.device),
                                      Path(model).stem)
    results = _evaluation(args).function()(classifier, args.data_dir, classifier.tau)
    for protocol, result in results.items():
        print(f'evaluate: {protocol}: {result.scored} test samples scored, '
              f'{result.without_body} without a body in any frame not scored', file=sys.stderr)
    excluded = next(iter(results.values())).excluded
    print(f"evaluate: left out of the folder: {excluded['listed_missing']} samples on the "
          f"missing-skeleton list, {excluded['beyond_ntu60']} NTU-120 files, "
          f"{len(excluded['unreadable'])} unreadable test files", file=sys.stderr)
    for reason in sorted(excluded['unreadable'].values()):
        print(f'evaluate: unreadable, not scored: {reason}', file=sys.stderr)
    accuracies = {protocol: result.accuracy for protocol, result in results.items()}
    table = format_accuracy_table([(classifier.name, accuracies)])
    samples = {protocol: {'scored': result.scored, 'without_body': result.without_body}
               for protocol, result in results.items()}
    return f'ntu: top-1 accuracy\n\n{table}', accuracy_record(
        classifier.name, accuracies, {'samples': samples, 'excluded': excluded})


def _run_tracker(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """A position model under tracker conditions, beside the baselines; recognition too."""
    from ngc_ros.evaluation.tracker_benchmark import (
        evaluate_conditions,
        format_conditions,
        recognition_on_test_files,
        unseen_sources,
    )
    model, runner = _position_runner(args)
    sources = unseen_sources(args.data_dir, args.clips_dir, tuple(runner.meta.class_names))
    results = evaluate_conditions(runner, sources)
    table = format_conditions(results, runner.meta.frame_period_s)
    record: dict[str, Any] = {'dataset': args.dataset, 'model': model, 'unit': 'm', 'results': [
        {'source': r.source, 'condition': r.condition, 'windows': r.windows,
         'errors': {k: v.tolist() for k, v in r.errors.items()}} for r in results]}
    text = f'{args.dataset}: mean per-joint position error (mm), body frame\n\n{table}'
    if args.confusion is not None:
        recognition = recognition_on_test_files(runner, args.data_dir)
        plot_confusion(recognition, args.confusion, f'{model} on the CMU test files')
        record['recognition'] = recognition.record()
        text += (f'\nrecognition: per frame {recognition.frame_accuracy:.3f}, per sequence '
                 f'{recognition.sequence_accuracy:.3f} ({recognition.sequences}); '
                 f'confusion matrix {args.confusion}')
    if args.markdown is not None:
        args.markdown.write_text(table)
    return text, record


def _position_runner(args: argparse.Namespace) -> tuple[str, Any]:
    """(name, runner) of the one position checkpoint a position benchmark scores."""
    if len(args.model) != 1 or args.model[0] in BASELINES:
        raise ValueError(f'{args.dataset}: give one position checkpoint, or "default" for the '
                         'embedded model (the baselines are scored beside it)')
    (model,) = args.model
    runner = load_runner(None if model == 'default' else _checkpoint_path(model), args.device)
    if runner.meta.representation != 'positions':
        raise ValueError(f'{model}: {args.dataset} scores position models; this one uses '
                         f'{runner.meta.representation!r} (use --dataset cmu-li)')
    return model, runner



def _ratio_range(errors: dict[str, Any]) -> str:
    """'a-b': the lowest and highest ratio of NGC's error to zero velocity's per horizon."""
    ratio = errors['NGC'] / errors['zero-velocity']
    return f'{ratio.min():.2f}-{ratio.max():.2f}'


def _run_people(args: argparse.Namespace) -> tuple[str, dict[str, Any]]:
    """The default model on H3.6M's test subject and on real tracker recordings."""
    from ngc_ros.data.real_sensors import load_real_sensors
    from ngc_ros.evaluation.bound_coverage import format_coverage, plot_coverage
    from ngc_ros.evaluation.people_benchmark import delay_summary, evaluate_people
    from ngc_ros.evaluation.stream_scoring import format_stream_scores
    from ngc_ros.evaluation.tracker_benchmark import format_conditions
    model, runner = _position_runner(args)
    if args.coverage_plot is not None and not runner.meta.bound_levels:
        raise ValueError(f'--coverage-plot: {model} has no calibrated bounds '
                         '(train --calibrate adds them)')
    sensors_dir = args.data_dir / 'real_sensors'
    sensors = load_real_sensors(sensors_dir) if sensors_dir.is_dir() else []
    if not sensors:
        print(f'evaluate: no real sensor recordings in {sensors_dir}: not scored',
              file=sys.stderr)
    subject = h36m.split_subject(args.split)
    results = evaluate_people(runner, args.data_dir, sensors, bounds=args.split == 'test',
                              subject=subject)
    period = runner.meta.frame_period_s
    recognition = results.recognition
    walking = ', '.join(f'{s.name} {100 * s.labels.count("walking") / len(s.labels):.0f} % '
                        f'({s.label_changes_per_minute:.1f} changes/min)'
                        for s in results.walking)
    text = (f'{args.dataset}: mean per-joint position error (mm), body frame, H3.6M '
            f'S{subject}\n\n'
            f'{format_conditions(results.motion, period)}\n'
            f'recognition on S{subject} (clean): per frame {recognition.frame_accuracy:.3f}, per '
            f'sequence {recognition.sequence_accuracy:.3f}; per frame in the controller '
            f"label set {recognition.frame_accuracy_in('controller'):.3f}\n"
            f'S{subject} walking takes streamed through the core (30 Hz Kinect-like tracker): '
            f'walking on {100 * results.walking_share():.1f} % of the ticks where the person '
            f'walks, {100 * results.take_share():.1f} % of all ({walking})\n'
            f'{delay_summary(results.change_delays())}\n'
            'the same takes as other walkers and trackers give them (walking on the ticks '
            'where the person walks; NGC over zero velocity, over the horizons): '
            + ', '.join(f'{view} {100 * results.walking_share(view):.1f} % '
                        f'({_ratio_range(results.view_errors(view))})'
                        for view in results.walker_views) + '\n')
    if results.sensors:
        text += ('\nreal sensor recordings, streamed at their own stamps and scored against '
                 f'their own later frames (mm)\n\n{format_stream_scores(results.sensors, period)}')
    rows = [(b.name, b.coverage) for b in results.bounds]
    if rows:
        text += '\n' + format_coverage(rows, period)
    if args.coverage_plot is not None:
        plot_coverage(rows, period, args.coverage_plot)
        text += f'\ncoverage plot {args.coverage_plot}\n'
    record: dict[str, Any] = {
        'dataset': args.dataset, 'model': model, 'unit': 'm', 'split': args.split,
        'subject': subject,
        'motion': [{'source': r.source, 'condition': r.condition, 'windows': r.windows,
                    'errors': {k: v.tolist() for k, v in r.errors.items()}}
                   for r in results.motion],
        'recognition': recognition.record(), 'walking_share': results.walking_share(),
        'walking_share_of_takes': results.take_share(),
        'walking_share_by_view': {view: results.walking_share(view)
                                  for view in results.walker_views},
        'errors_by_view': {view: {k: v.tolist() for k, v in results.view_errors(view).items()}
                           for view in results.walker_views},
        'walk_change_delays': [vars(d) for d in results.change_delays()],
        'walking': [s.record() for s in results.walking],
        'sensors': [s.record() for s in results.sensors],
        'bounds': [b.record() for b in results.bounds]}
    if args.confusion is not None:
        plot_confusion(recognition, args.confusion, f'{model} on H3.6M S5 (taxonomy)')
        text += f'\nconfusion matrix {args.confusion}'
    if args.markdown is not None:
        args.markdown.write_text(text)
    return text, record


def main(argv: Sequence[str] | None = None) -> int:
    """Run one evaluation; 0 on success, 2 (message on stderr) for bad input."""
    args = build_parser().parse_args(argv)
    run = {'motion': _run_motion, 'recognition': _run_ntu, 'tracker': _run_tracker,
           'people': _run_people}[_evaluation(args).kind]
    try:
        if args.split != 'test' or args.dense:
            _protocol_options(args)  # refuses a split or --dense the benchmark does not take
        if args.coverage_plot is not None and _evaluation(args).kind != 'people':
            people = [n for n in EVALUATED if BENCHMARKS[n].kind == 'people']
            raise ValueError(f'--coverage-plot applies to --dataset {" or ".join(people)}')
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
