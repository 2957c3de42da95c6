#!/usr/bin/env bash
# Reproduces docs/results/r2r_procedural_long.json and its README table: the agents trained
# well past the demo's 600 iterations on the default procedural world (seed 0: 80 houses,
# semantic features at noise 0, 5x5 locality map), small profile, seed 0, teacher forcing with
# a cosine decay, one core per run, two runs at a time.
#  1. the world, its features, the Locality Knowledge and a 5x5 predictor (4 epochs), as the
#     demo makes them (a few minutes);
#  2. VLN-BERT and WIN + VLN-BERT, ITERATIONS (default 12000) iterations each, on the
#     world's R2R train split (3,504 instructions);
#  3. the same two with half of every batch from the augmented paths of the train houses
#     (winnav augment --paths 30000 writes 28,666: the world's own instruction generator, so
#     the same kind of instruction as the scored ones).
# About 40 min per plain run and 50 per augmented one here, so about 1.5 h on 2 cores.
# Every step resumes: rerunning the script continues a run that --max-minutes (MINUTES per
# call, default 0 = no limit) or a kill stopped, from its last checkpoint.
# Usage: scripts/procedural_long_runs.sh [RUNS (default ../runs/procedural)]
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
runs="${1:-../runs/procedural}"
iterations="${ITERATIONS:-12000}"
minutes="${MINUTES:-0}"
D="$runs/world"
# shellcheck source=scripts/procedural_world_lib.sh
source scripts/procedural_world_lib.sh
procedural_world "$runs"
limit=()
[ "$minutes" -gt 0 ] && limit=(--max-minutes "$minutes")
train() {  # train RUN ARGS...: a fresh run, or the rest of an interrupted one
  local run="$1"; shift
  if [ -f "$run/report.json" ]; then return; fi
  if [ -f "$run/last.json" ]; then
    $W train --data "$D" --out "$run" --resume "${limit[@]}"
  else
    $W train --data "$D" --out "$run" "${limit[@]}" "$@"
  fi
}
common=(--features sem --locality "$runs/loc5" --iterations "$iterations" --validate-every 1500 --lr-schedule cosine
  --threads 1)
aug=(--aug "$runs/aug.json" --aug-ratio 0.5)
{ train "$runs/vlnbert" "${common[@]}" --agent vlnbert &
  train "$runs/win_vlnbert" "${common[@]}" --agent win-vlnbert &
  wait; }
{ train "$runs/vlnbert_aug" "${common[@]}" "${aug[@]}" --agent vlnbert &
  train "$runs/win_vlnbert_aug" "${common[@]}" "${aug[@]}" --agent win-vlnbert &
  wait; }
$W results collect --out docs/results/r2r_procedural_long.json \
  --caption "R2R on the default procedural world (seed 0), semantic features (noise 0), 5x5 predicted locality map, small profile, seed 0, teacher forcing, cosine lr (scripts/procedural_long_runs.sh)" \
  --run "VLN-BERT=$runs/vlnbert" \
  --run "WIN + VLN-BERT=$runs/win_vlnbert" \
  --run "VLN-BERT + augmented 0.5=$runs/vlnbert_aug" \
  --run "WIN + VLN-BERT + augmented 0.5=$runs/win_vlnbert_aug"
for r in vlnbert win_vlnbert vlnbert_aug win_vlnbert_aug; do
  $W results curves --run "$runs/$r" --out "docs/results/r2r_procedural_long_$r.png"
done
$W results readme
