"""Regenerate the bundled bags in this directory from the CMU clips in shared/data/cmu.

Run from the repository root: `.venv/bin/python bags/make_bags.py [--cmu-dir DIR]`.
The output is deterministic: rerunning it rewrites the same bytes.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ngc_ros.bags.bundled import make_bundled_bags
from ngc_ros.data.cmu_clips import default_cmu_dir

HERE = Path(__file__).resolve().parent


def main() -> None:
    """Write every bundled bag next to this script and list them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--cmu-dir', type=Path, default=default_cmu_dir(),
                        help='directory of the CMU clips (default: %(default)s)')
    args = parser.parse_args()
    for name, frames in make_bundled_bags(HERE, args.cmu_dir).items():
        size = sum(f.stat().st_size for f in (HERE / name).iterdir())
        print(f'{name}: {frames} frames, {size / 1024:.0f} KiB')


if __name__ == '__main__':
    main()
