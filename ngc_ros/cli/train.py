"""`train`: fit an NGC model on the CMU clips, H3.6M, CMU (Li et al.) or NTU RGB+D.

Defaults are the paper's: its network (NGCConfig) and its recipe (TrainingConfig:
losses, optimiser, schedule). A YAML file under params/ can set any field of either
or a run setting, and every field is also a flag (flags win over the YAML file,
which wins over the defaults).
"""
from __future__ import annotations

import argparse
import inspect
import json
import shlex
import sys
import time
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import torch
import yaml

from ngc_ros.data.datasets import dataset_choice
from ngc_ros.evaluation.heldout import compare_on_windows, format_comparison
from ngc_ros.model.checkpoint import (
    STORAGES,
    CheckpointError,
    CheckpointMeta,
    load_model,
    save_checkpoint,
)
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.device_names import device_name
from ngc_ros.model.devices import inference_device
from ngc_ros.model.ngc import NGCNet
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.data_sources import TrainingData
from ngc_ros.training.dataset_windows import WINDOWS, windows_of
from ngc_ros.training.recipe import TrainingConfig
from ngc_ros.training.trainer import (
    BEST_CHECKPOINT,
    SELECTION_CRITERIA,
    Trainer,
    TrainSettings,
    best_epoch,
    check_selection,
    with_training_record,
)
from ngc_ros.training.window_dataset import displacement_scale, expmap_stats, window_stats

#: The network's settings a run may choose (the data set the joints, bones and classes).
ARCHITECTURE: dict[str, object] = {f.name: f.default for f in fields(NGCConfig)
                                   if f.name not in ('edges', 'num_joints', 'num_classes')}
#: The recipe's settings, flat as in YAML files and flags, with their defaults.
RECIPE: dict[str, object] = TrainingConfig().to_dict()


def _flag_type(default):
    if isinstance(default, bool):
        return lambda text: text.lower() in ('1', 'true', 'yes', 'on')
    if isinstance(default, tuple):
        return lambda text: tuple(int(v) for v in text.split(','))
    return type(default)


def _default_strides() -> str:
    """Each dataset's default window stride, as its window builder sets it."""
    defaults = {name: inspect.signature(entry.builder).parameters.get('stride')
                for name, entry in WINDOWS.items()}
    return ', '.join(f'{name} {p.default}' if p is not None else f'{name} always 1'
                     for name, p in defaults.items())


def build_parser() -> argparse.ArgumentParser:
    """All flags: data, run settings, one per NGCConfig and per TrainingConfig field."""
    parser = argparse.ArgumentParser(
        prog='train', description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='example: train --data cmu-clips --data-dir ../shared/data/cmu '
               '--config params/train_default.yaml --out runs/default')
    parser.add_argument('--data', **dataset_choice('train', '--data'),
                        help='dataset (required)')
    parser.add_argument('--data-dir', type=Path, help='dataset root folder')
    parser.add_argument('--config', type=Path, help='YAML file with any of these settings')
    parser.add_argument('--out', type=Path, help='output folder (model.pt, state.pt, log.csv, '
                        'loss.png)')
    parser.add_argument('--resume', action='store_true', help='continue from OUT/state.pt')
    parser.add_argument('--seed', type=int, help='random seed (default 0)')
    parser.add_argument('--device', type=device_name,
                        help="'auto' (default: a GPU when torch sees one), 'cpu', 'cuda' or "
                             "'cuda:N'")
    parser.add_argument('--torch-threads', type=int, help='CPU threads (0 = torch default)')
    parser.add_argument('--actions', help='comma-separated subset of actions (' + ', '.join(
        name for name, entry in WINDOWS.items() if 'actions' in entry.options) + ')')
    parser.add_argument('--protocol', choices=('CS', 'CV', 'random'),
                        help='NTU split (default CS; random = half the performers by --seed)')
    parser.add_argument('--window-stride', type=int,
                        help=f'frames between training window starts (default: '
                             f'{_default_strides()})')
    parser.add_argument('--phases', type=int,
                        help='cmu-li: 2 also trains on the odd frames of the 2x downsampling, '
                             'a second view of every training file (default 1: the even '
                             'frames, as the literature; validation keeps those)')
    parser.add_argument('--refit', action=argparse.BooleanOptionalAction,
                        help='cmu-li, h36m: the final fit, once settings and the epoch count '
                             'were chosen on the held-out data: train on those too (every '
                             'training file; S11 with the other five) for --epochs and '
                             'export the last epoch (validation then measures seen data and '
                             'chooses nothing)')
    parser.add_argument('--mirror', action=argparse.BooleanOptionalAction,
                        help='h36m-cmu-positions: mirror a drawn half of the training takes '
                             'and files left to right (handedness and turning balanced; '
                             'validation stays as recorded)')
    parser.add_argument('--locomotion-labels', action=argparse.BooleanOptionalAction,
                        help="h36m-cmu-positions: label CMU's upright frames (walking, "
                             'gesturing, ball sports) by locomotion as H3.6M\'s are: '
                             '`walking` where the pelvis travels over 0.3 m/s')
    parser.add_argument('--synthetic', type=int,
                        help='cmu-clips: synthetic labelled sequences added to training')
    parser.add_argument('--export', type=Path, help='also write the final model here')
    parser.add_argument('--recognition-from', type=Path, metavar='CHECKPOINT',
                        help="start from CHECKPOINT's weights and train only its recognition "
                             'branch (action decoder and CRF) on these windows: the trunk and '
                             'the prediction branch stay bit for bit, so every predicted '
                             'future is unchanged, and its bounds are kept (an exported file; '
                             'needs --loss-lambda 0; --select-by val_total chooses by the '
                             'recognition loss)')
    parser.add_argument('--calibrate', type=Path, metavar='CHECKPOINT',
                        help="train nothing: calibrate the 'unknown' floor (for the node's "
                             'default label set) and the prediction bounds of CHECKPOINT '
                             "anew on this recipe's held-out recordings and rewrite it, "
                             'weights unchanged')
    parser.add_argument('--select-by', choices=SELECTION_CRITERIA,
                        help='how the exported epoch is chosen on the validation '
                             "windows: 'val_error' (default, the lowest mean joint error), "
                             "'val_total' (eq. 18's joint loss, prediction + lambda x "
                             "recognition) or 'val_error_near_best_accuracy' (the lowest "
                             'error among the epochs within 1 point of the best accuracy; '
                             'needs --keep-epochs)')
    parser.add_argument('--keep-epochs', action=argparse.BooleanOptionalAction,
                        help='also keep every epoch as OUT/epoch_NNN.pt')
    parser.add_argument('--storage', choices=STORAGES,
                        help='how the exported file stores its weights (default float32; '
                             'float16 halves the file, int8 quarters its matrices)')
    for title, defaults in (('network (NGCConfig; paper defaults)', ARCHITECTURE),
                            ('recipe: losses, optimiser, schedule (TrainingConfig; paper '
                             'defaults)', RECIPE)):
        group = parser.add_argument_group(title)
        for name, default in defaults.items():
            group.add_argument('--' + name.replace('_', '-'), dest=name,
                               type=_flag_type(default), help=f'default {default}')
    return parser


def resolve(args: argparse.Namespace) -> dict:
    """Defaults < YAML file < flags, as one flat dict."""
    settings = {'seed': 0, 'device': 'auto', 'torch_threads': 0, 'protocol': 'CS',
                'synthetic': 0, 'storage': 'float32', 'select_by': 'val_error',
                'keep_epochs': False}
    if args.config is not None:
        loaded = yaml.safe_load(args.config.read_text()) or {}
        if not isinstance(loaded, dict):
            raise ValueError(f'{args.config}: expected a mapping of settings')
        known = set(ARCHITECTURE) | set(RECIPE) | set(vars(args))
        unknown = sorted(set(k.replace('-', '_') for k in loaded) - known)
        if unknown:
            raise ValueError(f'{args.config}: unknown settings {unknown}')
        settings.update({k.replace('-', '_'): v for k, v in loaded.items()})
    settings.update({k: v for k, v in vars(args).items() if v is not None and k != 'config'})
    for required in ('data', 'data_dir', 'out'):
        if settings.get(required) is None:
            raise ValueError(f'--{required.replace("_", "-")} is required (flag or YAML)')
    if settings['storage'] not in STORAGES:
        raise ValueError(f"storage must be one of {', '.join(STORAGES)} "
                         f"(got {settings['storage']!r})")
    check_selection(settings['select_by'], bool(settings['keep_epochs']) or bool(
        settings.get('refit')))
    weight = settings.get('loss_lambda', RECIPE['loss_lambda'])
    if settings.get('recognition_from') and weight != 0:
        raise ValueError('--recognition-from trains the recognition branch alone: give '
                         f'--loss-lambda 0 (got {weight})')
    if settings.get('refit') and settings['select_by'] != 'val_error':
        raise ValueError('--refit exports the last epoch (its validation data trained): '
                         f"select_by {settings['select_by']!r} does not apply")
    if windows_of(settings['data']).validation_is_test and (
            settings['select_by'] != 'val_error'):
        raise ValueError(f"{settings['data']} validates on its test half and exports the "
                         f"last epoch: select_by {settings['select_by']!r} does not apply")
    inference_device(settings['device'])  # a missing GPU: refused before any data is read
    return settings


def load_data(settings: dict) -> TrainingData:
    """The windows of the dataset named by ``settings['data']``, built by its registry entry."""
    defaults = NGCConfig()
    tau, horizon = settings.get('tau', defaults.tau), settings.get('horizon', defaults.horizon)
    training = windows_of(settings['data'])
    for option, flag in (('phases', '--phases'), ('refit', '--refit'), ('mirror', '--mirror'),
                         ('locomotion_labels', '--locomotion-labels')):
        given = settings.get(option)
        if given is not None and given is not False and option not in training.options:
            applies = ', '.join(name for name, entry in WINDOWS.items()
                                if option in entry.options)
            raise ValueError(f"{flag} applies to {applies} only, not to {settings['data']}")
    return training.build(Path(settings['data_dir']), tau, horizon, {
        'actions': tuple(settings['actions'].split(',')) if settings.get('actions') else None,
        'stride': settings.get('window_stride') or None, 'protocol': settings['protocol'],
        'seed': settings['seed'], 'synthetic_count': settings['synthetic'],
        'phases': settings.get('phases'), 'refit': settings.get('refit'),
        'mirror': settings.get('mirror'),
        'locomotion_labels': settings.get('locomotion_labels')})


def make_meta(settings: dict, data: TrainingData, argv: list[str]) -> CheckpointMeta:
    """Checkpoint metadata: config sized to the data, statistics, provenance."""
    hyper = {name: settings[name] for name in ARCHITECTURE if name in settings}
    stats = (expmap_stats(data.train) if data.representation == 'expmap'
             else window_stats(data.train))
    if hyper.get('displacement_scale') == 0:   # 0 = measure it on the training data
        hyper['displacement_scale'] = displacement_scale(data.train, stats)
    config = NGCConfig(num_joints=len(data.joint_names), num_classes=len(data.class_names),
                       edges=data.edges, **hyper)
    return CheckpointMeta(
        config=config, layout=data.layout, joint_names=data.joint_names,
        frame_period_s=data.frame_period_s, class_names=data.class_names,
        norm_mean=tuple(stats.mean.ravel().tolist()),
        norm_std=tuple(stats.std.ravel().tolist()),
        representation=data.representation, root_relative=data.body_relative,
        canonical_heading=data.body_relative, heading_joints=data.heading_joints,
        taxonomy=data.taxonomy,
        training={'command': 'train ' + shlex.join(argv), 'data': data.description,
                  'seed': settings['seed'], 'train_windows': len(data.train),
                  'val_windows': len(data.val), 'refit': bool(settings.get('refit'))})


#: The submodule ``--recognition-from`` trains: the action decoder with its CRF.
RECOGNITION_BRANCH = 'action_decoder'


def recognition_start(path: Path, meta: CheckpointMeta
                      ) -> tuple[CheckpointMeta, dict[str, torch.Tensor]]:
    """(``meta`` with the network and normalisation of checkpoint ``path``, its weights)
    for a run that retrains only the recognition branch on this run's windows; the
    checkpoint's own provenance is kept under ``training['recognition_from']``, and its
    prediction bounds (they bound its predictions, which the run does not change). Refused
    unless it reads the windows as this run does (layout, joints, classes, rate, frame,
    tau and horizon)."""
    model, base = load_model(path)
    reads = ('layout', 'joint_names', 'class_names', 'frame_period_s', 'representation',
             'root_relative', 'canonical_heading', 'heading_joints')
    differ = [name for name in reads if getattr(base, name) != getattr(meta, name)]
    if differ:
        raise ValueError(f'--recognition-from {path}: it reads windows otherwise than this '
                         f'run ({", ".join(differ)} differ)')
    if (base.config.tau, base.config.horizon) != (meta.config.tau, meta.config.horizon):
        raise ValueError(f'--recognition-from {path}: its windows are tau {base.config.tau}, '
                         f'horizon {base.config.horizon}; this run\'s tau {meta.config.tau}, '
                         f'horizon {meta.config.horizon}')
    training = dict(meta.training, recognition_from={'file': str(path),
                                                     'training': base.training})
    if 'bound_calibration' in base.training:
        training['bound_calibration'] = base.training['bound_calibration']
    return replace(meta, config=base.config, norm_mean=base.norm_mean,
                   norm_std=base.norm_std, bound_levels=base.bound_levels,
                   bound_radii=base.bound_radii, bound_spread=base.bound_spread,
                   training=training), model.state_dict()


def make_recipe(settings: dict) -> TrainingConfig:
    """The run's recipe: the defaults, with what the YAML file and flags set."""
    return TrainingConfig.from_dict({name: settings[name] for name in RECIPE
                                     if name in settings})


def run(argv: list[str]) -> int:
    """Train, report held-out errors next to the baselines, optionally export."""
    settings = resolve(build_parser().parse_args(argv))
    recipe = make_recipe(settings)      # bad settings refused before any data is read
    refit = bool(settings.get('refit'))
    data = load_data(settings)
    if settings.get('calibrate'):
        return recalibrate(Path(settings['calibrate']), data, settings['storage'])
    # An epoch is chosen on the validation windows only when they are held out: not
    # after a refit (they trained) nor where they are the benchmark's test data.
    chooses = not (refit or windows_of(settings['data']).validation_is_test)
    meta, initial = make_meta(settings, data, argv), None
    if settings.get('recognition_from'):
        meta, initial = recognition_start(Path(settings['recognition_from']), meta)
    print(f'{data.description}: {len(data.train)} training / {len(data.val)} validation '
          f'windows, {meta.config.num_joints} joints, classes {list(data.class_names)}')
    trainer = Trainer(meta, recipe, data.train, data.val, TrainSettings(
        out_dir=settings['out'], seed=settings['seed'], device=settings['device'],
        resume=settings.get('resume', False), torch_threads=settings['torch_threads'],
        select_by=settings['select_by'], keep_epochs=bool(settings['keep_epochs']),
        keep_best=chooses, initial_state=initial,
        train_only=None if initial is None else RECOGNITION_BRANCH))
    start = time.perf_counter()
    rows = trainer.run()
    if not trainer.group.is_main:
        return 0
    minutes = (time.perf_counter() - start) / 60
    out = Path(settings['out'])
    # Early stopping: the best epoch by select_by (a run resumed from a state written
    # before best.pt existed falls back to its latest epoch). A refit has seen its
    # validation data and NTU's are its test half, so those keep the epoch count they
    # were given: the last epoch.
    chosen_epoch = best_epoch(rows, settings['select_by']) if chooses else len(rows)
    chosen = (out / BEST_CHECKPOINT if (out / BEST_CHECKPOINT).is_file() and chooses
              else out / 'model.pt')
    selected_by = (settings['select_by'] if chooses else 'last epoch (refit)' if refit
                   else 'last epoch (validation is the test half)')
    model, meta = load_model(chosen)
    runner = ModelRunner(model, meta)
    results = compare_on_windows('NGC', runner.predict, data.val)
    table = format_comparison(results, meta.frame_period_s,
                              *((1000.0, 'mm') if meta.representation == 'positions'
                                else (1.0, 'data units')))
    seen, how = (('held-out validation windows', f'lowest {selected_by}') if chooses
                 else ('validation windows, also trained on', selected_by) if refit
                 else ('test windows, logged only', selected_by))
    print(f'\n{seen} ({len(data.val)}), {chosen.name} of {len(rows)} epochs '
          f'({how}: epoch {chosen_epoch}):')
    print(table)
    summary = {'epochs': len(rows), 'checkpoint': chosen.name, 'best_epoch': chosen_epoch,
               'select_by': selected_by,
               'val_accuracy': rows[chosen_epoch - 1]['val_accuracy'],
               'horizons_ms': [round((k + 1) * meta.frame_period_s * 1000)
                               for k in range(meta.horizon)],
               'heldout_error': {k: v.tolist() for k, v in results.items()}}
    (Path(settings['out']) / 'summary.json').write_text(json.dumps(summary, indent=1))
    if settings.get('export'):
        unit = 'm' if meta.representation == 'positions' else 'exp-map units'
        final = with_training_record(
            meta, epochs_run=len(rows), exported=chosen.name,
            selected_by=selected_by, selected_epoch=chosen_epoch,
            train_minutes_this_run=round(minutes, 1),
            heldout_mean_joint_error={k: [round(float(e), 5) for e in v]
                                      for k, v in results.items()},
            heldout_error_unit=unit)
        if data.taxonomy and data.held_out_clips:
            final = calibrated(model, final, data,
                               bounds=initial is None or final.bound_levels is None)
        save_checkpoint(settings['export'], model, final, settings['storage'])
        print(f'exported {settings["export"]}')
    return 0


def calibrated(model: NGCNet, meta: CheckpointMeta, data: TrainingData,
               bounds: bool = True) -> CheckpointMeta:
    """``meta`` with the ``unknown`` floor and (``bounds``) the prediction bounds
    calibrated on the held-out recordings, streamed once, each recorded in its provenance
    (:mod:`ngc_ros.evaluation.label_calibration`, :mod:`~ngc_ros.evaluation.bound_calibration`).
    Without ``bounds`` the meta's own are kept (a retrained recognition branch: the
    predictions they bound are its start checkpoint's)."""
    from ngc_ros.evaluation.bound_calibration import calibrate_bounds
    from ngc_ros.evaluation.held_out_streams import stream_held_out
    from ngc_ros.evaluation.label_calibration import calibrate_unknown
    runner = ModelRunner(model, meta)
    streams = stream_held_out(runner, data.held_out_clips)
    calibration = calibrate_unknown(runner, streams)
    print(f'unknown floor {calibration.unknown_below:.3f} on {calibration.ticks} held-out '
          f'ticks: accuracy {calibration.accuracy:.3f}, {calibration.unknown_share:.1%} '
          f'become unknown, accuracy of the rest {calibration.accepted_accuracy:.3f}; '
          f'first ticks: {", ".join(f"{v:.3f}" for v in calibration.unknown_below_first)}')
    meta = replace(with_training_record(meta, unknown_calibration=calibration.record()),
                   unknown_below=calibration.unknown_below,
                   unknown_below_first=calibration.unknown_below_first)
    if not bounds:
        return meta
    fitted = calibrate_bounds(streams)
    print(fitted.summary(meta.frame_period_s))
    bound_levels, bound_radii = fitted.as_meta()
    return replace(with_training_record(meta, bound_calibration=fitted.record()),
                   bound_levels=bound_levels, bound_radii=bound_radii,
                   bound_spread=fitted.spread)


def recalibrate(path: Path, data: TrainingData, storage: str) -> int:
    """Rewrite checkpoint ``path`` with its floor calibrated on ``data``'s held-out clips."""
    if not (data.taxonomy and data.held_out_clips):
        raise ValueError(f'--calibrate needs a recipe with a taxonomy and held-out recordings '
                         f'({data.description.split(":")[0]} has none)')
    model, meta = load_model(path)
    save_checkpoint(path, model, calibrated(model, meta, data), storage)
    print(f'rewrote {path}')
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point: clear one-line errors instead of tracebacks for bad input."""
    argv = sys.argv[1:] if argv is None else argv
    torch.use_deterministic_algorithms(True, warn_only=True)
    np.set_printoptions(precision=4)
    try:
        return run(argv)
    except (ValueError, FileNotFoundError, CheckpointError, yaml.YAMLError) as exc:
        print(f'train: error: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:    # --out not writable, no space, a file where a folder goes
        print(f'train: error: {exc.filename or ""}: {exc.strerror or exc}', file=sys.stderr)
        return 7


if __name__ == '__main__':
    sys.exit(main())
