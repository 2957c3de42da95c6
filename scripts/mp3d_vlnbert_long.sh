#!/usr/bin/env bash
# The VLN-BERT pair trained long on Matterport3D R2R (issue 17: the best agent; issue 18: does
# WIN + VLN-BERT beat VLN-BERT?). VLN-BERT's step costs about half of TD-STP's, so it can be
# trained several times longer in the same hours.
#  1. VLN-BERT and WIN + VLN-BERT (5x5 predicted map of MP3D_RUNS/loc5) from scratch,
#     ITERATIONS (default 24000) teacher-forced iterations of 8 instructions with the cosine
#     decay, validated every 3000, small profile, semantic features at noise 0, seed 0, one
#     core each, side by side;
#  2. the RL stage of each best.pt: 1500 iterations with the sampled pass (--rl-weight 1), lr
#     1e-4 cosine, one core each, side by side.
# MAX_MINUTES (minutes per train call) stops a run at a checkpoint; rerunning the script
# continues it. Writes docs/results/r2r_mp3d_vlnbert_long.json, the curves and the README
# table after step 1 (its two rows), and again after step 2 (all four).
# Usage: scripts/mp3d_vlnbert_long.sh [RUNS (default ../runs/vlnbert_long)] [MP3D_RUNS
# (default ../runs/mp3d)] [MP3D_ROOT]; WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/vlnbert_long}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
iterations="${ITERATIONS:-24000}"
common=(--data "$D" --features "$F" --task r2r --threads 1 --seed 0)
long=("${common[@]}" --iterations "$iterations" --validate-every 3000 --lr-schedule cosine)
train "$runs/vlnbert" "${long[@]}" --agent vlnbert > "$runs/vlnbert.log" 2>&1 &
train "$runs/win-vlnbert" "${long[@]}" --agent win-vlnbert --locality "$mp3d/loc5" > "$runs/win-vlnbert.log" 2>&1 &
wait
caption="The VLN-BERT pair trained long on Matterport3D R2R from scratch: semantic features (noise 0), small profile, seed 0, $iterations teacher-forced iterations with a cosine lr, one core per run (scripts/mp3d_vlnbert_long.sh)"
rows=(--run "VLN-BERT, $iterations iterations=$runs/vlnbert"
  --run "WIN + VLN-BERT (5x5 predicted map), $iterations iterations=$runs/win-vlnbert")
collect() {  # collect RUN_NAME...: the table of rows, the curves of the named runs, the README
  $W results collect --out docs/results/r2r_mp3d_vlnbert_long.json --caption "$caption" "${rows[@]}"
  local r
  for r in "$@"; do $W results curves --run "$runs/$r" --out "docs/results/r2r_mp3d_vlnbert_long_${r//-/_}.png"; done
  $W results readme
}
finished vlnbert win-vlnbert
collect vlnbert win-vlnbert
rl=("${common[@]}" --iterations 1500 --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1)
train "$runs/vlnbert_rl" "${rl[@]}" --agent vlnbert --init "$runs/vlnbert/best.pt" > "$runs/vlnbert_rl.log" 2>&1 &
train "$runs/win-vlnbert_rl" "${rl[@]}" --agent win-vlnbert --locality "$mp3d/loc5" \
  --init "$runs/win-vlnbert/best.pt" > "$runs/win-vlnbert_rl.log" 2>&1 &
wait
finished vlnbert_rl win-vlnbert_rl
rows=(--run "VLN-BERT, $iterations iterations=$runs/vlnbert" --run "VLN-BERT, best.pt + RL=$runs/vlnbert_rl"
  --run "WIN + VLN-BERT (5x5 predicted map), $iterations iterations=$runs/win-vlnbert"
  --run "WIN + VLN-BERT (5x5 predicted map), best.pt + RL=$runs/win-vlnbert_rl")
caption="${caption% (scripts/*}, then 1500 iterations of each best.pt with RL at lr 1e-4 cosine (scripts/mp3d_vlnbert_long.sh)"
collect vlnbert_rl win-vlnbert_rl
