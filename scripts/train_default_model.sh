#!/usr/bin/env bash
# The embedded default model by its recipe, in two stages (README, "The embedded default
# model"), each resumable: run the script again after a stop and it goes on.
#   1. the network, jointly trained on Human3.6M + CMU (params/train_default.yaml):
#      runs/default/export.pt;
#   2. its recognition branch retrained on the locomotion labels (CMU's upright frames
#      `walking` where the pelvis travels), the trunk and the prediction branch frozen
#      (train --recognition-from): runs/default_labels/export.pt, copied to
#      ngc_ros/resources/default_model.pt.
# Usage: scripts/train_default_model.sh [DATA_DIR]   (default: ../shared/data beside the
# repository). A stage 2 older than stage 1's export is redone.
set -euo pipefail
data=../shared/data
if [ $# -ge 1 ]; then data=$(cd "$1" && pwd); fi
cd "$(dirname "$0")/.."

# stage OUT [train flags]: done when OUT/export.pt exists, resumed when OUT/state.pt does.
stage() {
  local out=$1
  shift
  if [ -f "$out/export.pt" ]; then
    echo "$out/export.pt exists: stage done"
    return
  fi
  local resume=()
  if [ -f "$out/state.pt" ]; then resume=(--resume); fi
  .venv/bin/train --config params/train_default.yaml --data-dir "$data" --out "$out" \
    --export "$out/export.pt" "$@" "${resume[@]}"
}

stage runs/default
if [ -f runs/default_labels/export.pt ] &&
   [ runs/default/export.pt -nt runs/default_labels/export.pt ]; then
  rm -rf runs/default_labels      # started from an older stage 1
fi
stage runs/default_labels --locomotion-labels --recognition-from runs/default/export.pt \
  --loss-lambda 0 --epochs 3 --select-by val_total
cp runs/default_labels/export.pt ngc_ros/resources/default_model.pt
echo "wrote ngc_ros/resources/default_model.pt"
