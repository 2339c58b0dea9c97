"""`record`: write DDS topics into an MCAP bag as they arrive.

Stops at the end of `--duration`, on Ctrl-C or on SIGTERM; in every case the bag is
finalised (index, summary and metadata.yaml written) and keeps everything received.
"""

from __future__ import annotations

import ngc_ros.cli.single_thread  # noqa: F401  (first: before numpy and torch load)

# isort: split
import argparse
import math
import sys

from ngc_ros.bags.errors import exit_on_bag_error
from ngc_ros.bags.live import STOP_REQUESTS, BagRecorder, RosSession
from ngc_ros.bags.writer import BagWriter

# Small chunks: a recorder killed without warning loses at most this much data.
RECORD_CHUNK_BYTES = 64 * 1024
DISCOVERY_PERIOD_S = 0.2


def build_parser() -> argparse.ArgumentParser:
    """Command-line interface of `record`."""
    parser = argparse.ArgumentParser(
        prog='record', description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog='example: record run1 --topics /human/skeleton /human/action --duration 60')
    parser.add_argument('output', help='bag directory to create (a name ending in .mcap '
                                       'writes a single MCAP file instead)')
    parser.add_argument('--topics', nargs='+', required=True, metavar='TOPIC',
                        help='topics to record; each is subscribed once it has a publisher, '
                             'with that publisher\'s type and QoS')
    parser.add_argument('--duration', type=float, default=math.inf, metavar='S',
                        help='stop after S seconds (default: until Ctrl-C or SIGTERM)')
    parser.add_argument('--overwrite', action='store_true',
                        help='replace an existing bag at OUTPUT')
    return parser


@exit_on_bag_error('record')
def main(argv: list[str] | None = None) -> int:
    """Record until the duration ends or a stop is requested; print what was recorded."""
    args = build_parser().parse_args(argv)
    with BagWriter(args.output, overwrite=args.overwrite,
                   chunk_bytes=RECORD_CHUNK_BYTES) as writer:
        with RosSession('ngc_ros_record') as session:
            recorder = BagRecorder(session.node, writer, args.topics)
            session.node.create_timer(DISCOVERY_PERIOD_S, recorder.discover)
            print(f'recording {", ".join(recorder.pending)} into {args.output}', flush=True)
            try:
                session.spin_for(args.duration)
            except STOP_REQUESTS:
                pass
    for topic in recorder.subscribed:
        print(f'  {topic}: {recorder.received[topic]} messages')
    for topic in recorder.pending:
        print(f'  {topic}: never published', file=sys.stderr)
    print(f'wrote {writer.message_count} messages to {args.output}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
