#!/usr/bin/env bash
# How much of an agent pair's RL result is the choice of checkpoint on val_unseen: best.pt is the
# validation of the best val_unseen SPL, so the split that is reported also chose the model. This
# scores each RL seed of scripts/rl_stage_seeds.sh (PAIR=vlnbert, default, or stp) three ways,
# from the runs' own validations (nothing is trained or run again): at best.pt, at the validation
# of the best val_seen SPL (val_unseen plays no part), and at the last validation (no choice at
# all). The caption says where each agent's Matterport3D best.pt, the RL stage's start, was taken:
# where that is the stage's last validation, the last-validation rows owe nothing to val_unseen.
# Writes docs/results/r2r_mp3d_rl_seeds_selection.json (PAIR=stp: ..._stp.json) and the README
# table.
# Usage: scripts/rl_seeds_selection.sh [CHAIN (default ../runs/rl_restart, PAIR=stp:
# ../runs/rl_restart_stp)] [SEEDS_RUNS (default ../runs/rl_seeds)]; SEEDS (default 3); WINNAV
# names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_rl_seeds_selection
chain="${1:-../runs/rl_restart${chain_pair:+_stp}}"
seeds_runs="${2:-../runs/rl_seeds}"
seeds="${SEEDS:-3}"
require_seeds "$seeds"
start() {  # start NAME: where NAME's Matterport3D best.pt was taken, in words
  python3 - "$chain/${1}_mp3d" <<'PY'
import json, sys
run = sys.argv[1]
try:
    best = json.load(open(f"{run}/report.json"))["best_iteration"]
    last = json.load(open(f"{run}/last.json"))["iteration"]
except (OSError, ValueError, KeyError) as e:
    sys.exit(f"rl_seeds_selection.sh: {run}: no report.json or last.json with an iteration ({e})")
print(f"its last validation ({last})" if best == last else f"iteration {best} of {last}, by val_unseen SPL")
PY
}
rows=()
for r in "$b" "$w"; do
  label="$(label_of "$r")"
  for ((s = 0; s < seeds; s++)); do
    run="$(seed_run "$r" "$s")"
    rows+=(--run "$label, best.pt (best val_unseen SPL)=$run"
           --run-val-seen "$label, best val_seen SPL=$run"
           --run-last "$label, last validation=$run")
  done
done
$W results collect --out "docs/results/$results.json" \
  --caption "The RL seeds of scripts/rl_stage_seeds.sh ($seeds seeds, 3000 iterations validated every 750) scored at best.pt (the validation of the best val_unseen SPL, as in the other tables), at the validation of the best val_seen SPL, and at the last validation; they start from the Matterport3D best.pt of $base_label at $(start "$b") and of $win_label at $(start "$w") (scripts/rl_seeds_selection.sh)" \
  "${rows[@]}"
$W results readme
