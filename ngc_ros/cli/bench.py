"""`bench`: is the predictor real-time, and how does NGC compare with the baselines?

Measures, on this machine, and prints one markdown table (with the CPU, core count,
library versions and this command line):

  roofline  the machine's peak for a large float32 product (GFLOP/s, 1 thread) and the
            floor: the time of exactly the network's own products (shapes and counts
            from the model's config) at batch 1 and at the replay batch size. Every
            latency and throughput row of the other sections also prints its ratio to
            the floor of the same work ("x floor"), measured in the same run, so a
            figure means the same on any machine;
  ticks     latency of the inference core (push + step, batch 1), p50/p99/max, for
            N = 25 and 32 joints, tau = 10 and 50, horizon 10 and 25, on 1 and 2
            threads (random-init models of those shapes) on ONNX Runtime, and the
            plain torch forward and int8 beside it for the default shape; and what
            the prediction bounds add to a tick (µs: the core's tracker, the bounds
            message, the spheres in the markers);
  dds       end-to-end latency publisher -> `predictor` process -> subscriber from the
            header stamps, at 30 and 120 Hz input, with the node's CPU % and RSS at the
            start and the end;
  replay    offline replay throughput of a bag (frames/s, x real time), one tick per
            network call and batched, on 1 and 2 threads;
  training  Trainer throughput (sequences/s) for the default config on 2 threads;
  precision float32 and int8 inference (ONNX Runtime) side by side
            on the held-out CMU windows: batch-1 latency, throughput at the replay batch
            size and a batched replay of the bag, each with its speed-up; the mean joint
            error per horizon and its change against float32; the share of identical
            action labels;
  compare   NGC, zero velocity, constant velocity and a residual GRU seq2seq baseline
            of similar size side by side: batch-1 latency and held-out mean joint
            error per horizon on the real CMU clips. The GRU is trained on the first
            run (fixed seed and step count) and cached in --cache-dir.

The full run takes about 6 minutes on 2 cores (about 8 the first time, while the GRU
baseline trains); --quick shortens every measurement to a smoke test of seconds.
"""
from __future__ import annotations

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import argparse
import os
import sys
import tempfile
from pathlib import Path

import torch

from ngc_ros.bench import report
from ngc_ros.bench.bound_cost import measure_bound_cost
from ngc_ros.bench.comparison import SEQ2SEQ_NAME, compare_predictors
from ngc_ros.bench.core_ticks import TickShape, tick_grid
from ngc_ros.bench.dds_latency import measure_dds
from ngc_ros.bench.machine import load_row, machine_rows
from ngc_ros.bench.precision_comparison import compare_precisions
from ngc_ros.bench.replay_throughput import (
    DEMO_BAG,
    batched_windows_per_s,
    measure_replay,
    replay_grid,
    synthetic_bag,
)
from ngc_ros.bench.roofline import Floors, peak_gflops
from ngc_ros.bench.shapes import bench_meta
from ngc_ros.bench.training_throughput import measure_training
from ngc_ros.data.cmu_clips import default_cmu_dir
from ngc_ros.model.checkpoint import CheckpointError
from ngc_ros.model.config import NGCConfig
from ngc_ros.model.device_names import DEVICE_HELP, device_name
from ngc_ros.model.devices import DeviceUnavailable, inference_device
from ngc_ros.model.precision_names import PRECISIONS
from ngc_ros.model.runner import ModelRunner, default_model_path
from ngc_ros.model.seq2seq_baseline import Seq2SeqPredictor
from ngc_ros.pipeline.contract import DEFAULT_BATCH_SIZE
from ngc_ros.training.baseline_training import BaselineSettings, cached_seq2seq
from ngc_ros.training.data_sources import cmu_clips_data

SECTIONS = ('roofline', 'ticks', 'dds', 'replay', 'training', 'precision', 'compare')
DEFAULT_SHAPE = (25, 10, 10)


def full_grid() -> list[TickShape]:
    """torch and ONNX Runtime side by side at the default shape (and int8 on 1 thread),
    then ONNX Runtime everywhere."""
    shapes = [TickShape(*DEFAULT_SHAPE, threads, engine) for threads in (1, 2)
              for engine in ('torch', 'onnx')]
    shapes.insert(2, TickShape(*DEFAULT_SHAPE, 1, 'onnx', 'int8'))
    shapes += [TickShape(n, tau, h, threads) for n in (25, 32) for tau in (10, 50)
               for h in (10, 25) for threads in (1, 2) if (n, tau, h) != DEFAULT_SHAPE]
    return shapes


def build_parser() -> argparse.ArgumentParser:
    """Command-line interface of `bench`."""
    parser = argparse.ArgumentParser(
        prog='bench', description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='examples:\n'
               '  bench | tee benchmark_table.md\n'
               '  bench --sections ticks compare --quick')
    parser.add_argument('--model', type=Path,
                        help='trained NGC checkpoint (ntu-25, the CMU clips; default: the '
                             'embedded default model) for dds, replay and compare')
    parser.add_argument('--sections', nargs='+', choices=SECTIONS, default=list(SECTIONS),
                        help='what to measure (default: everything)')
    parser.add_argument('--quick', action='store_true',
                        help='seconds instead of minutes: default shape only, 5 s of DDS per '
                             'rate, a 2-step GRU (numbers are not meaningful)')
    parser.add_argument('--data-dir', type=Path, default=default_cmu_dir(),
                        help='the CMU clips (default: %(default)s)')
    parser.add_argument('--bag', type=Path, default=DEMO_BAG,
                        help='bag to replay (default: %(default)s; a synthetic bag is '
                             'written when it is missing)')
    parser.add_argument('--cache-dir', type=Path, default=Path('runs/bench'),
                        help='where the trained GRU baseline is kept (default: %(default)s)')
    parser.add_argument('--ticks', type=int, default=200, help='timed ticks per shape')
    parser.add_argument('--tick-budget-s', type=float, default=8.0,
                        help='stop a shape after this long even with fewer ticks')
    parser.add_argument('--dds-seconds', type=float, default=60.0,
                        help='measured seconds per input rate (>= 60 for the real figures)')
    parser.add_argument('--rates', type=float, nargs='+', default=[30.0, 120.0],
                        help='DDS input rates in Hz')
    parser.add_argument('--domain-id', type=int, default=201 + os.getpid() % 30,
                        help='ROS_DOMAIN_ID for the DDS run (default: 201 + pid %% 30)')
    parser.add_argument('--training-windows', type=int, default=480,
                        help='training windows per timed epoch')
    parser.add_argument('--baseline-steps', type=int, default=BaselineSettings.steps,
                        help='Adam steps of the GRU baseline (default: %(default)s)')
    parser.add_argument('--latency-samples', type=int, default=200,
                        help='batch-1 calls per predictor in compare')
    parser.add_argument('--precision-repeats', type=int, default=30,
                        help='batched calls per precision in the precision section')
    parser.add_argument('--precision-replays', type=int, default=3,
                        help='replays of the bag per precision, in turns (the median counts)')
    parser.add_argument('--device', type=device_name, default='cpu', metavar='DEVICE',
                        help=f'where replay and training run: {DEVICE_HELP}; default cpu '
                             '(the other sections are the CPU\'s)')
    parser.add_argument('--floor-repeats', type=int, default=50,
                        help='passes of the network\'s products per floor (the best counts)')
    return parser


def _quick(args: argparse.Namespace) -> None:
    """Shrink every measurement to seconds."""
    args.ticks, args.tick_budget_s, args.dds_seconds = 20, 2.0, 5.0
    args.training_windows, args.baseline_steps, args.latency_samples = 32, 2, 5
    args.floor_repeats, args.precision_repeats, args.precision_replays = 5, 3, 1


def _progress(text: str) -> None:
    print(f'bench: {text}', file=sys.stderr, flush=True)


def run(args: argparse.Namespace, model: Path, workdir: Path) -> list[report.Row]:
    """Every requested section's rows, in the order of SECTIONS."""
    rows: list[report.Row] = []
    floors = Floors(repeats=args.floor_repeats)
    config = ModelRunner.from_checkpoint(model).meta.config
    if 'roofline' in args.sections:
        _progress('roofline: peak product rate and the network\'s floor')
        peak = peak_gflops()
        rows += report.roofline_rows(peak, [floors.get(config, batch)
                                            for batch in (1, DEFAULT_BATCH_SIZE)])
    if 'ticks' in args.sections:
        shapes = full_grid()
        if args.quick:
            shapes = [s for s in shapes if s.threads == 1 and
                      (s.num_joints, s.tau, s.horizon) == DEFAULT_SHAPE]
        _progress(f'core ticks for {len(shapes)} shapes')
        results = tick_grid(workdir, shapes, args.ticks, args.tick_budget_s)
        rows += report.tick_rows(results, [floors.get(_shape_config(s), 1) for s in shapes])
        _progress('prediction bounds per tick')
        rows += report.bound_rows(measure_bound_cost(ticks=3 * args.ticks))
    if 'dds' in args.sections:
        _progress(f'DDS end to end at {args.rates} Hz, {args.dds_seconds:g} s each')
        rows += report.dds_rows(measure_dds(model, workdir, args.rates, args.dds_seconds,
                                            args.domain_id), floors.get(config, 1))
    if 'replay' in args.sections:
        bag = args.bag if args.bag.exists() else synthetic_bag(workdir / 'synthetic_bag')
        _progress(f'offline replay of {bag}')
        rows += report.replay_rows(
            replay_grid(bag, model, workdir, args.device),
            batched_windows_per_s(model, DEFAULT_BATCH_SIZE, device=args.device),
            DEFAULT_BATCH_SIZE, {b: floors.get(config, b) for b in (1, DEFAULT_BATCH_SIZE)})
    if 'training' in args.sections:
        _progress('training throughput')
        result = measure_training(workdir, args.training_windows, device=args.device)
        training_config = bench_meta(result.num_joints, result.tau, result.horizon).config
        rows += report.training_rows(result, floors.get(training_config, result.batch_size))
    if 'precision' in args.sections:
        rows += _precisions(args, model, workdir, floors)
    if 'compare' in args.sections:
        rows += _comparison(args, model, floors)
    return rows


def _precisions(args: argparse.Namespace, model: Path, workdir: Path, floors: Floors
                ) -> list[report.Row]:
    meta = ModelRunner.from_checkpoint(model).meta
    val = cmu_clips_data(args.data_dir, meta.tau, meta.horizon, meta.frame_period_s).val
    precisions = list(PRECISIONS)
    _progress(f'precisions {precisions} on {len(val)} held-out windows')
    rows = compare_precisions(model, val, DEFAULT_BATCH_SIZE, args.latency_samples,
                              args.precision_repeats, precisions)
    bag = args.bag if args.bag.exists() else synthetic_bag(workdir / 'synthetic_bag')
    measure_replay(bag, model, workdir)  # warm-up
    runs: dict[str, list] = {p: [] for p in precisions}
    for _ in range(args.precision_replays):  # in turns: a passing load hits all alike
        for p in precisions:
            runs[p].append(measure_replay(bag, model, workdir, precision=p))
    replays = {p: sorted(results, key=lambda r: r.wall_s)[len(results) // 2]
               for p, results in runs.items()}
    return report.precision_rows(rows, replays, meta.frame_period_s, len(val),
                                 {b: floors.get(meta.config, b) for b in (1, DEFAULT_BATCH_SIZE)})


def _shape_config(shape: TickShape) -> NGCConfig:
    """The config of the random-init checkpoint that tick_grid builds for ``shape``."""
    return bench_meta(shape.num_joints, shape.tau, shape.horizon).config


def _comparison(args: argparse.Namespace, model: Path, floors: Floors) -> list[report.Row]:
    runner = ModelRunner.from_checkpoint(model, threads=1)
    meta = runner.meta
    data = cmu_clips_data(args.data_dir, meta.tau, meta.horizon, meta.frame_period_s)
    settings = BaselineSettings(steps=args.baseline_steps)
    _progress(f'GRU baseline ({settings.steps} steps; cached in {args.cache_dir})')
    gru, cached = cached_seq2seq(args.cache_dir, data.train, settings, data.description)
    _progress('held-out comparison')
    rows = compare_predictors(runner, Seq2SeqPredictor(gru), data, args.latency_samples)
    trained = gru.meta.training
    note = (f'{trained["steps"]} Adam steps, batch {trained["batch_size"]}, seed '
            f'{trained["seed"]}, {"cached" if cached else "trained in this run"}')
    return report.comparison_rows(rows, meta.frame_period_s, {SEQ2SEQ_NAME: note},
                                  floors.get(meta.config, 1))


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print its table; 2 when the model cannot be used."""
    argv = sys.argv[1:] if argv is None else argv
    args = build_parser().parse_args(argv)
    if args.quick:
        _quick(args)
    torch.set_num_threads(1)
    try:
        model = args.model or default_model_path()
        ModelRunner.from_checkpoint(model)
        inference_device(args.device)
    except (CheckpointError, DeviceUnavailable) as error:
        print(f'bench: {error}', file=sys.stderr)
        return 2
    header = report.machine_table_rows(machine_rows(argv, args.device))
    with tempfile.TemporaryDirectory(prefix='ngc_bench_') as workdir:
        rows = run(args, Path(model), Path(workdir))
    footer = report.machine_table_rows([load_row('end')])
    print(report.markdown_table(header + rows + footer))
    return 0


if __name__ == '__main__':
    sys.exit(main())
