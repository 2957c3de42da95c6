#!/usr/bin/env bash
# Map dropout for WIN + STP (issue 18: maps the agent can trust). The RL stage of
# scripts/mp3d_procedural_init_stp.sh (1500 iterations of the procedural-start best.pt,
# --rl-weight 1, lr 1e-4 cosine, seed 0, one core each, side by side) again with
# `--map-dropout P` for P in DROPOUTS (default "0.3 0.5"): each training episode's map is blank
# with probability P, so the agent must also navigate from the views alone. Validation never
# drops a map. The stages of TD-STP and WIN + STP are the controls. Writes
# docs/results/r2r_mp3d_win_map_dropout.json and its README table.
# Usage: scripts/win_map_dropout.sh [STP_RUNS (default ../runs/mp3d_stp)] [OUT (default
# ../runs/mapdrop)] [MP3D_ROOT]; WINNAV names another winnav binary. Resumes.
set -euo pipefail
cd "$(dirname "$0")/.."
stp="${1:-../runs/mp3d_stp}"
runs="${2:-../runs/mapdrop}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh "$runs" ../runs/mp3d "${3:-../shared/data/mp3d}"
for r in tdstp_rl win-stp_rl; do
  [ -f "$stp/$r/report.json" ] || { echo "win_map_dropout.sh: $stp/$r/report.json: missing (run scripts/mp3d_procedural_init_stp.sh first)" >&2; exit 1; }
done
read -r -a dropouts <<< "${DROPOUTS:-0.3 0.5}"
names=()
for p in "${dropouts[@]}"; do
  names+=("win-stp_rl_drop$p")
  train "$runs/win-stp_rl_drop$p" --data "$D" --features "$F" --task r2r --agent win-stp --locality "$mp3d/loc5" \
    --init "$stp/win-stp/best.pt" --iterations 1500 --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1 \
    --threads 1 --seed 0 --map-dropout "$p" > "$runs/win-stp_rl_drop$p.log" 2>&1 &
done
wait
finished "${names[@]}"
rows=(--run "TD-STP, the RL stage=$stp/tdstp_rl" --run "WIN + STP (5x5 predicted map), the RL stage=$stp/win-stp_rl")
for p in "${dropouts[@]}"; do rows+=(--run "WIN + STP (5x5 predicted map), map dropout $p=$runs/win-stp_rl_drop$p"); done
$W results collect --out docs/results/r2r_mp3d_win_map_dropout.json \
  --caption "WIN + STP's RL stage with map dropout (each training episode's map blank with the given probability; validation keeps every map): 1500 iterations of the procedural-start best.pt, --rl-weight 1, lr 1e-4 cosine, seed 0, one core each (scripts/win_map_dropout.sh)" \
  "${rows[@]}"
for p in "${dropouts[@]}"; do
  $W results curves --run "$runs/win-stp_rl_drop$p" --out "docs/results/r2r_mp3d_win_map_dropout_${p//./}.png"
done
$W results readme
