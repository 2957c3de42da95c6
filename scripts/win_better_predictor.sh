#!/usr/bin/env bash
# WIN + STP trained on better maps (issue 18): the RL stage of scripts/mp3d_procedural_init_stp.sh
# (1500 iterations of the procedural-start WIN + STP best.pt, --rl-weight 1, lr 1e-4 cosine,
# seed 0, one core each, the two runs side by side) again, on two better 5x5 predictors of
# scripts/locality_scale.sh instead of the 2-epoch Matterport3D one (59.3 val_unseen mIoU):
# 6 Matterport3D epochs (65.5) and 80 procedural houses + 6 Matterport3D epochs (67.0). Then each
# run, and the original RL run, on its own map and on the ground-truth map
# (scripts/win_map_quality.sh), and docs/results/r2r_mp3d_win_predictors.json with its README table.
# Usage: scripts/win_better_predictor.sh [STP_RUNS (default ../runs/mp3d_stp)] [PREDICTORS
# (default ../runs/proc1k)] [MP3D_ROOT]; WINNAV names another winnav binary. Resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/mp3d_stp}"
pred="${2:-../runs/proc1k}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh "$runs" ../runs/mp3d "${3:-../shared/data/mp3d}"
rl=(--data "$D" --features "$F" --agent win-stp --init "$runs/win-stp/best.pt" --iterations 1500
  --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0)
train "$runs/win-stp_rl_mp3d6" "${rl[@]}" --locality "$pred/loc5_mp3d6" > "$runs/win-stp_rl_mp3d6.log" 2>&1 &
train "$runs/win-stp_rl_80ft6" "${rl[@]}" --locality "$pred/loc5_80_ft6" > "$runs/win-stp_rl_80ft6.log" 2>&1 &
wait
finished win-stp_rl_mp3d6 win-stp_rl_80ft6
for r in win-stp_rl win-stp_rl_mp3d6 win-stp_rl_80ft6; do
  WINNAV="$W" MP3D_ROOT="$D" bash scripts/win_map_quality.sh "$runs/$r" "$runs/mapq_$r"
done
$W results collect --out docs/results/r2r_mp3d_win_predictors.json \
  --caption "WIN + STP's RL stage on three 5x5 predictors (val_unseen mIoU 59.3, 65.5, 67.0): 1500 iterations of the procedural-start best.pt, lr 1e-4 cosine, seed 0, one core each (scripts/win_better_predictor.sh)" \
  --run "WIN + STP + RL, 2-epoch Matterport3D predictor (59.3 mIoU)=$runs/win-stp_rl" \
  --run "WIN + STP + RL, 6-epoch Matterport3D predictor (65.5 mIoU)=$runs/win-stp_rl_mp3d6" \
  --run "WIN + STP + RL, 80 procedural houses + 6 Matterport3D epochs (67.0 mIoU)=$runs/win-stp_rl_80ft6"
$W results readme
