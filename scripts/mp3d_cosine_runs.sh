#!/usr/bin/env bash
# Reproduces docs/results/r2r_mp3d_cosine.json and its README table: TD-STP and WIN + STP
# (5x5 predicted map) from scratch on Matterport3D R2R, semantic features at noise 0, small
# profile, seed 0: 14000 teacher-forced iterations of 8 instructions with a cosine decay to
# 0.1 x lr, validated every 2000, one core each, side by side (about 110 min here). Then the
# language ablation of each best.pt (agent run --instructions none | mismatched) on both
# validation splits, scored into RUNS/ablation_<agent>_<split>_<instructions>.json.
# Every run resumes: rerunning the script continues one that MAX_MINUTES (minutes per call,
# default none) or a kill stopped. Usage: scripts/mp3d_cosine_runs.sh [RUNS (default
# ../runs/long)] [FEATURES_DIR (default ../runs/mp3d)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/long}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
common=(--data "$D" --features "$F" --task r2r --iterations 14000 --validate-every 2000 --lr-schedule cosine
  --threads 1 --seed 0)
train "$runs/tdstp" "${common[@]}" --agent tdstp > "$runs/tdstp.log" 2>&1 &
train "$runs/win-stp" "${common[@]}" --agent win-stp --locality "$mp3d/loc5" > "$runs/win-stp.log" 2>&1 &
wait
finished tdstp win-stp
$W results collect --out docs/results/r2r_mp3d_cosine.json \
  --caption "R2R on Matterport3D from scratch: semantic features (noise 0), small profile, seed 0, 14000 teacher-forced iterations with a cosine lr, one core each (scripts/mp3d_cosine_runs.sh)" \
  --run "TD-STP=$runs/tdstp" \
  --run "WIN + STP (5x5 predicted map)=$runs/win-stp"
for a in tdstp win-stp; do
  $W results curves --run "$runs/$a" --out "docs/results/r2r_mp3d_cosine_$a.png"
  for split in val_seen val_unseen; do
    for i in as-given none mismatched; do
      out="$runs/ablation_${a}_${split}_$i"
      $W agent run --run "$runs/$a" --data "$D" --split "$split" --instructions "$i" --out "$out.preds.json"
      $W eval --data "$D" --split "$split" --preds "$out.preds.json" --json > "$out.json"
    done
  done
done
$W results readme
