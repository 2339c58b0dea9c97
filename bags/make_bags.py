"""Regenerate the bundled bags in this directory from the CMU clips in shared/data/cmu.

Run from the repository root: `.venv/bin/python bags/make_bags.py [--cmu-dir DIR]`.
The output is deterministic: rerunning it rewrites the same bytes. What the bags hold:
`ngc_ros.bags.dataset_bags`.
"""

from __future__ import annotations

from pathlib import Path

from ngc_ros.bags.dataset_bags import make_bags_main

if __name__ == '__main__':
    make_bags_main(Path(__file__).resolve().parent)
