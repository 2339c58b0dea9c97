#!/usr/bin/env bash
# One command for a developer or CI: set up .venv, lint, run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh
.venv/bin/ruff check .
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
# Tests play bags to node processes on the same small machine: one OpenMP/OpenBLAS
# thread per computing thread (see ngc_ros/cli/single_thread.py).
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
exec .venv/bin/python -m pytest "$@"
