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
.venv/bin/python -m pytest "$@"
# The tests marked `trains` check outcomes of real training runs. A test that holds only
# for one CPU's rounding would fail on a user's machine: with no arguments (the whole
# suite, as CI runs it), run them again on torch's portable kernels instead of the
# AVX2/AVX-512 ones (ATEN_CPU_CAPABILITY=default: other sums, other losses).
if [ $# -eq 0 ]; then
  ATEN_CPU_CAPABILITY=default .venv/bin/python -m pytest -q -m trains
fi
