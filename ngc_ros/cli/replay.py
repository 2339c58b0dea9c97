"""`replay`: run the predictor over a skeleton bag, offline or live on DDS.

Offline (`--output OUT_BAG`): the bag's skeleton messages go through the very decoding,
inference core and message building the node uses, with bag time as the clock, as fast
as the CPU allows; every output topic is written to OUT_BAG (byte-identical for the same
bag, model, parameters and batch size) and a summary is printed: frames, ticks, rejected
frames per reason, the action timeline and its label changes per minute, the agreement
with the bag's ground truth (mapped onto the model's classes through the checkpoint's
taxonomy), the prediction error against the bag's own later frames per horizon, and the
throughput. The node's parameters, the label filter's (label_dwell_s,
label_evidence_power, label_unknown_below) among them, come from --params-file.
`--batch-size` ticks share one network call (default 32); `--batch-size 1` gives the
live node's numbers bit for bit, larger batches differ from them at float32 rounding
only, as the online blend carries it (below 1e-4 m; the labels the same on the bundled
bags). `--workers N` runs the network calls in N forked processes while this one decodes,
pushes and writes (the same output bytes as without; on an idle 2-core machine
`--workers 2` was fastest).

Live (`--live`): the bag is published onto DDS in real time (or `--rate` times faster)
with /clock for nodes running with use_sim_time; `--record OUT_BAG` records the node's
outputs meanwhile.
"""

from __future__ import annotations

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import argparse
import dataclasses
import sys

from ngc_ros.bags.errors import exit_on_bag_error
from ngc_ros.bags.live import PlaybackSettings, play_live
from ngc_ros.bags.reader import BagReader
from ngc_ros.bags.writer import BagWriter
from ngc_ros.model.device_names import DEVICE_HELP, device_name
from ngc_ros.model.precision_names import PRECISIONS
from ngc_ros.pipeline.contract import DEFAULT_BATCH_SIZE, NODE_OUTPUT_TOPICS


def build_parser() -> argparse.ArgumentParser:
    """Command-line interface of `replay`."""
    parser = argparse.ArgumentParser(
        prog='replay', description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='examples:\n'
               '  replay bags/demo_walk --output out/walk_predictions\n'
               '  replay bags/demo_walk --live --rate 2 --record out/walk_live')
    parser.add_argument('bag', help='input bag: rosbag2 directory or .mcap file')
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument('--output', metavar='OUT_BAG',
                      help='offline: write the predictions to this new bag')
    mode.add_argument('--live', action='store_true', help='publish the bag onto DDS')
    parser.add_argument('--overwrite', action='store_true',
                        help='replace an existing OUT_BAG')

    offline = parser.add_argument_group('offline replay')
    offline.add_argument('--model', metavar='CKPT',
                         help='checkpoint (default: params file model_path, else the '
                              'embedded default model)')
    offline.add_argument('--params-file', metavar='YAML',
                         help='node parameters (params/predictor.yaml format); the same '
                              'values the node would run with')
    offline.add_argument('--batch-size', type=int, default=DEFAULT_BATCH_SIZE, metavar='N',
                         help='ticks per network call (default: %(default)s; 1 = bit-identical '
                              'to the live node)')
    offline.add_argument('--workers', type=int, default=0, metavar='N',
                         help='processes running the network calls beside this one '
                              '(default 0: all in this one; 2 on an idle 2-core machine); '
                              'the output is the same')
    offline.add_argument('--precision', choices=PRECISIONS,
                         help="inference precision (default: the params file's, float32); "
                              "int8: ONNX Runtime's dynamic quantisation of the Bi-LSTM")
    offline.add_argument('--device', type=device_name, metavar='DEVICE',
                         help=f"where the network runs: {DEVICE_HELP}; overrides the params "
                              "file's device (default cpu; a GPU: one process, no --workers)")
    offline.add_argument('--no-progress', action='store_true', help='no progress bar')
    offline.add_argument('--salvage', action='store_true',
                         help='read a damaged bag chunk by chunk: replay every message it '
                              'still holds and report how many were recovered and lost')

    live = parser.add_argument_group('live playback')
    live.add_argument('--rate', type=float, default=1.0,
                      help='playback speed factor (default 1: real time)')
    live.add_argument('--topics', nargs='+', metavar='TOPIC',
                      help='topics to publish (default: all topics of the bag)')
    live.add_argument('--clock-hz', type=float, default=100.0,
                      help='/clock publication rate between messages; 0 disables /clock')
    live.add_argument('--record', metavar='OUT_BAG',
                      help="record the node's outputs into this new bag")
    live.add_argument('--record-topics', nargs='+', metavar='TOPIC',
                      default=list(NODE_OUTPUT_TOPICS),
                      help='topics to record (default: %(default)s)')
    live.add_argument('--wait', type=float, default=10.0, metavar='S',
                      help='wait up to S seconds for a subscriber and for a publisher on '
                           'every recorded topic before playing (default: %(default)s)')
    live.add_argument('--linger', type=float, default=1.0, metavar='S',
                      help='keep recording S seconds after the last message (default: '
                           '%(default)s)')
    return parser


def _replay_live(args: argparse.Namespace) -> int:
    reader = BagReader(args.bag)
    for topic in args.topics or ():
        reader.require_topic(topic)
    settings = PlaybackSettings(topics=args.topics, rate=args.rate, clock_hz=args.clock_hz,
                                wait_s=args.wait, linger_s=args.linger)
    if args.record:
        with BagWriter(args.record, overwrite=args.overwrite) as writer:
            result = play_live(reader, settings, writer, args.record_topics)
    else:
        result = play_live(reader, settings)
    for missing in result.not_ready:
        print(f'warning: played without waiting longer for {missing}', file=sys.stderr)
    total = sum(result.published.values())
    print(f'published {total} messages in {result.wall_s:.1f} s'
          + (' (stopped early)' if result.stopped else ''))
    for topic, count in result.published.items():
        print(f'  {topic}: {count}')
    if args.record:
        print(f'recorded into {args.record}:')
        for topic, count in sorted(result.recorded.items()):
            print(f'  {topic}: {count}')
        for topic in result.never_published:
            print(f'  {topic}: never published', file=sys.stderr)
    if result.damage is not None:
        raise result.damage
    return 0


def _replay_offline(args: argparse.Namespace) -> int:
    # These load torch and the model: only for offline replay.
    from ngc_ros.bags.offline_replay import load_parameters, run_offline_replay
    params = load_parameters(args.params_file, args.model)
    if args.precision:
        params = dataclasses.replace(params, precision=args.precision)
    if args.device:
        params = dataclasses.replace(params, device=args.device)
    run_offline_replay(args.bag, args.output, params,
                       overwrite=args.overwrite, progress=not args.no_progress,
                       batch_size=args.batch_size, salvage=args.salvage,
                       workers=args.workers)
    return 0


@exit_on_bag_error('replay')
def main(argv: list[str] | None = None) -> int:
    """Replay a bag offline or live; returns the exit status."""
    args = build_parser().parse_args(argv)
    return _replay_live(args) if args.live else _replay_offline(args)


if __name__ == '__main__':
    sys.exit(main())
