#!/usr/bin/env bash
# Agent SR by map quality (issue 18): one trained WIN run's best.pt navigates Matterport3D R2R
# val_unseen on maps of different quality, with no retraining: its own predictor, other
# predictors of its grid (`agent run --locality`), the ground-truth map, the ground-truth cells at
# random positions (random-dir) and a random one. Each writes OUT/preds_NAME.json and
# OUT/eval_NAME.json (winnav eval --json) and a line of the table printed at the end. One core,
# about 3 minutes a map here.
# Usage: scripts/win_map_quality.sh RUN OUT [NAME=PREDICTOR_RUN ...] (the own, gt, random-dir and
# random maps always run); MP3D_ROOT (default ../shared/data/mp3d); WINNAV names another binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
D="${MP3D_ROOT:-../shared/data/mp3d}"
run="${1:?usage: scripts/win_map_quality.sh RUN OUT [NAME=PREDICTOR_RUN ...]}"
out="${2:?usage: scripts/win_map_quality.sh RUN OUT [NAME=PREDICTOR_RUN ...]}"
shift 2
mkdir -p "$out"
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
score() {  # score NAME AGENT_RUN_ARGS...: the run's best.pt on val_unseen with those overrides
  local name="$1"; shift
  rescore "$run" val_unseen "$out/preds_$name.json" "$out/eval_$name.json" "$@"
}
names=(own)
score own
for spec in "$@"; do
  score "${spec%%=*}" --locality "${spec#*=}"
  names+=("${spec%%=*}")
done
score gt --map gt
score random-dir --map random-dir
score random --map random
names+=(gt random-dir random)
printf '%-12s %6s %6s %6s\n' map SR SPL nDTW
for n in "${names[@]}"; do
  python3 -c 'import json, sys; e = json.load(open(sys.argv[2])); print("%-12s %6.1f %6.1f %6.1f" % (sys.argv[1], e["sr"], e["spl"], e["ndtw"]))' "$n" "$out/eval_$n.json"
done
