#!/usr/bin/env bash
# Reproduces the agent tables of the README: the main table on the procedural world with 3
# seeds (mean ± std), the same on real Matterport3D R2R with semantic features, and the
# test-time map-type ablation of WIN + STP (the predicted-map model run with each map source).
# Usage: scripts/agent_table.sh [OUT (default build/agents)] [MP3D_ROOT] [MP3D_SEEDS (default 3)]
# Times measured on 2 cores: about 45 min for the procedural part (15 runs), about 75 min per
# Matterport3D seed (5 runs of 3000 iterations, 9x9 locality map: the defaults with --data).
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
out="${1:-build/agents}"
mp3d="${2:-../shared/data/mp3d}"
seeds="${3:-3}"
ablation() {  # ablation ROOT RUN: the predicted-map WIN + STP with every map source
  for map in random random-dir predicted gt; do
    $W agent run --run "$2" --data "$1" --split val_unseen --map "$map" --out "$2/preds_$map.json" 2>/dev/null
    printf '%-10s ' "$map"
    $W eval --data "$1" --split val_unseen --preds "$2/preds_$map.json" --json
  done
}
$W demo --out "$out/procedural" --seeds 3
ablation "$out/procedural/world" "$out/procedural/runs/win-stp/seed0"
if [ -d "$mp3d/connectivity" ]; then
  $W demo --data "$mp3d" --out "$out/mp3d" --seeds "$seeds"  # 3000 iterations, the default with --data
  ablation "$mp3d" "$out/mp3d/runs/win-stp/seed0"
fi
