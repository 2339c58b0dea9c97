"""`demo`: the whole loop on the bundled demo bag, live on DDS.

Starts the predictor node as its own process (with use_sim_time), plays the demo bag
(CMU walk, as a jittery 30 Hz tracker with a gap delivers it) onto DDS in real time with
/clock, records the node's outputs, then replays the same bag offline through the same
core and prints its summary, checks that live and offline predictions agree, and draws
observed, predicted and true future skeletons with the action timeline into a PNG.

Outputs in --out: live/ (recorded node outputs), offline/ (offline replay), demo.png and
predictor.log.
"""

from __future__ import annotations

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import argparse
import dataclasses
import sys
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

from msg_adapters.diagnostics import array_statuses
from ngc_ros.bags.dataset_bags import BUNDLED_LAYOUT as DEMO_LAYOUT
from ngc_ros.bags.errors import ConfigurationError, exit_on_bag_error
from ngc_ros.bags.live import PlaybackResult, PlaybackSettings, play_live
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter
from ngc_ros.pipeline.contract import DIAGNOSTICS_TOPIC, NODE_OUTPUT_TOPICS

PACKAGE = 'ngc_ros'
DEMO_BAG = 'bags/demo_walk'
PARAMS_FILE = 'params/predictor.yaml'
NODE_START_TIMEOUT_S = 60.0


def shipped(relative: str) -> Path:
    """A file shipped with the package: from the source tree, else the install's share."""
    source_tree = Path(__file__).resolve().parents[2] / relative
    if source_tree.exists():
        return source_tree
    try:
        return Path(get_package_share_directory(PACKAGE)) / relative
    except PackageNotFoundError:
        return Path(sys.prefix) / 'share' / PACKAGE / relative


def build_parser() -> argparse.ArgumentParser:
    """Command-line interface of `demo`."""
    parser = argparse.ArgumentParser(prog='demo', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--bag', type=Path, default=shipped(DEMO_BAG),
                        help='skeleton bag to play (default: %(default)s)')
    parser.add_argument('--input-layout', default=DEMO_LAYOUT,
                        help="joint layout of the bag's skeletons (default: %(default)s)")
    parser.add_argument('--out', type=Path, default=Path('out/demo'),
                        help='output directory, replaced on every run (default: %(default)s)')
    parser.add_argument('--model', help='checkpoint (default: the embedded default model)')
    parser.add_argument('--params-file', type=Path, default=shipped(PARAMS_FILE),
                        help='node parameters (default: %(default)s)')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='playback speed factor (default: real time)')
    parser.add_argument('--wait', type=float, default=NODE_START_TIMEOUT_S, metavar='S',
                        help='how long the node may take to start (default: %(default)s)')
    return parser


def _print_live(result: PlaybackResult, live: Path) -> None:
    """What was played and what the node answered, with its own latency report."""
    print(f'live: played {sum(result.published.values())} messages in {result.wall_s:.1f} s; '
          f'recorded into {live}: '
          + ', '.join(f'{t} {n}' for t, n in sorted(result.recorded.items())))
    reports = list(BagReader(live).messages([DIAGNOSTICS_TOPIC])) if result.recorded.get(
        DIAGNOSTICS_TOPIC) else []
    if reports:
        _, statuses = array_statuses(reports[-1].decode())
        values = statuses[0].values
        print(f"  node: inference latency p50 {values.get('inference_latency_p50_ms')} ms, "
              f"p99 {values.get('inference_latency_p99_ms')} ms, "
              f"{values.get('skipped_frames')} frames skipped")


@exit_on_bag_error('demo')
def main(argv: list[str] | None = None) -> int:
    """Run the demo; 0 when the node answered and the outputs were written."""
    args = build_parser().parse_args(argv)
    # The node, the core and torch load here, after --help had its chance to be quick.
    from ngc_ros.bags.demo_figure import render_demo_figure
    from ngc_ros.bags.live import NodeProcess
    from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
    from ngc_ros.bags.output_comparison import compare_predictions

    reader = BagReader(args.bag)
    params = dataclasses.replace(load_parameters(args.params_file, args.model),
                                 input_layout=args.input_layout)
    reader.require_topic(params.input_topic)
    live, offline = args.out / 'live', args.out / 'offline'
    # A deep input queue: a node that stalls for a moment on a small machine then still
    # sees every frame, so its predictions can be compared with the offline replay.
    overrides = {'use_sim_time': 'true', 'input_layout': args.input_layout,
                 'qos_depth': '1000'}
    if args.model:
        overrides['model_path'] = str(Path(args.model).resolve())
    print(f'starting the predictor node and playing {args.bag} ...', flush=True)
    with NodeProcess(args.params_file, overrides, args.out / 'predictor.log') as node:
        with BagWriter(live, overwrite=True) as writer:
            result = play_live(reader, PlaybackSettings(rate=args.rate, wait_s=args.wait,
                                                        linger_s=2.0),
                               writer, NODE_OUTPUT_TOPICS, partner_alive=node.alive)
    if not result.recorded or not any(result.recorded.values()):
        raise ConfigurationError(f'the node produced no output; its log ends with:\n'
                                 f'{node.log_tail()}')
    _print_live(result, live)
    # One tick per network call, as the live node runs: the comparison is then exact.
    summary = run_offline_replay(args.bag, offline, params, overwrite=True, progress=False,
                                 batch_size=1)
    print('live vs offline: ' + compare_predictions(BagReader(live),
                                                     BagReader(offline)).describe())
    png = render_demo_figure(reader, BagReader(live), args.input_layout, summary.layout,
                             args.out / 'demo.png', summary.class_names, summary.taxonomy,
                             label_set=summary.label_set)
    print(f'figure: {png}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
