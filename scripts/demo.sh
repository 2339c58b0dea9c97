#!/usr/bin/env bash
# One command for a newcomer: set up .venv, then run the live demo
# (demo bag played onto DDS -> predictor node -> outputs recorded -> summary + PNG).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
exec .venv/bin/demo "$@"
