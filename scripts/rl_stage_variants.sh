#!/usr/bin/env bash
# Variants of the RL stage of scripts/mp3d_procedural_init_stp.sh (1500 iterations of the
# procedural-start best.pt, --rl-weight 1, lr 1e-4 cosine, seed 0, one core each, two at a
# time), each changing one thing. TD-STP: less regularisation (feature dropout 0.1 instead of
# 0.3, dropout 0.05 instead of 0.1), none (dropout 1e-4 both, the smallest the flags take, and
# no weight decay), and the history teacher at weight 1 instead of 0.4; WIN + STP: less
# regularisation. The stages themselves are the controls. Writes docs/results/r2r_mp3d_rl_variants.json and its README table.
# Usage: scripts/rl_stage_variants.sh [STP_RUNS (default ../runs/mp3d_stp)] [OUT (default
# ../runs/reg)] [MP3D_ROOT]; WINNAV names another winnav binary. Resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
stp="${1:-../runs/mp3d_stp}"
runs="${2:-../runs/reg}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh "$runs" ../runs/mp3d "${3:-../shared/data/mp3d}"
[ -f "$stp/tdstp_rl/report.json" ] || { echo "rl_stage_variants.sh: $stp/tdstp_rl/report.json: missing (run scripts/mp3d_procedural_init_stp.sh first)" >&2; exit 1; }
rl=(--data "$D" --features "$F" --task r2r --agent tdstp --init "$stp/tdstp/best.pt" --iterations 1500
  --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0)
train "$runs/tdstp_rl_lowdrop" "${rl[@]}" --feature-dropout 0.1 --dropout 0.05 > "$runs/tdstp_rl_lowdrop.log" 2>&1 &
train "$runs/tdstp_rl_teacher1" "${rl[@]}" --teacher-weight 1 > "$runs/tdstp_rl_teacher1.log" 2>&1 &
wait
train "$runs/tdstp_rl_nodrop" "${rl[@]}" --feature-dropout 0.0001 --dropout 0.0001 --weight-decay 0 > "$runs/tdstp_rl_nodrop.log" 2>&1 &
train "$runs/win-stp_rl_lowdrop" --data "$D" --features "$F" --task r2r --agent win-stp --locality "$mp3d/loc5" \
  --init "$stp/win-stp/best.pt" --iterations 1500 --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1 \
  --threads 1 --seed 0 --feature-dropout 0.1 --dropout 0.05 > "$runs/win-stp_rl_lowdrop.log" 2>&1 &
wait
finished tdstp_rl_lowdrop tdstp_rl_nodrop tdstp_rl_teacher1 win-stp_rl_lowdrop
$W results collect --out docs/results/r2r_mp3d_rl_variants.json \
  --caption "The STP agents' RL stage and variants of it: 1500 iterations of the procedural-start best.pt (val_unseen SR 40.8 TD-STP, 38.6 WIN + STP), --rl-weight 1, lr 1e-4 cosine, seed 0, one core each (scripts/rl_stage_variants.sh)" \
  --run "TD-STP, the RL stage (feature dropout 0.3, dropout 0.1, history teacher 0.4)=$stp/tdstp_rl" \
  --run "TD-STP, feature dropout 0.1, dropout 0.05=$runs/tdstp_rl_lowdrop" \
  --run "TD-STP, no dropout, no weight decay=$runs/tdstp_rl_nodrop" \
  --run "TD-STP, history teacher weight 1=$runs/tdstp_rl_teacher1" \
  --run "WIN + STP (5x5 predicted map), the RL stage=$stp/win-stp_rl" \
  --run "WIN + STP (5x5 predicted map), feature dropout 0.1, dropout 0.05=$runs/win-stp_rl_lowdrop"
for v in lowdrop:tdstp_rl_lowdrop nodrop:tdstp_rl_nodrop teacher1:tdstp_rl_teacher1 win_lowdrop:win-stp_rl_lowdrop; do
  $W results curves --run "$runs/${v#*:}" --out "docs/results/r2r_mp3d_rl_variants_${v%%:*}.png"
done
$W results readme
