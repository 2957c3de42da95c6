#!/usr/bin/env bash
# The medium profile (256-d, small's depth; train/AgentProfile.h) against the small one on
# Matterport3D R2R: TD-STP from scratch with the recipe of scripts/mp3d_cosine_runs.sh (14000
# teacher-forced iterations of 8 instructions, cosine decay to 0.1 x lr, validated every 2000,
# semantic features at noise 0, seed 0, one core). The run takes several sessions here (about
# 0.7 iterations/s): MAX_MINUTES (minutes per call) stops it at a checkpoint and rerunning the
# script continues it. Each call then writes docs/results/r2r_mp3d_medium.json beside the small
# run of scripts/mp3d_cosine_runs.sh (SMALL_RUN, default ../runs/long/tdstp); an unfinished run
# gives its best validation so far. Usage: scripts/mp3d_medium.sh [RUNS (default ../runs/medium)]
# [FEATURES_DIR (default ../runs/mp3d)] [MP3D_ROOT]; WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/medium}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
small="${SMALL_RUN:-../runs/long/tdstp}"
train "$runs/tdstp" --data "$D" --features "$F" --task r2r --agent tdstp --profile medium --iterations 14000 \
  --validate-every 2000 --lr-schedule cosine --threads 1 --seed 0 > "$runs/tdstp.log" 2>&1
$W results collect --out docs/results/r2r_mp3d_medium.json \
  --caption "TD-STP at two widths on Matterport3D R2R from scratch: semantic features (noise 0), seed 0, 14000 teacher-forced iterations with a cosine lr, one core; an unfinished run shows its best validation so far (scripts/mp3d_medium.sh)" \
  --run "TD-STP, small profile (128-d)=$small" \
  --run "TD-STP, medium profile (256-d)=$runs/tdstp"
$W results readme
[ -f "$runs/tdstp/report.json" ] || echo "mp3d_medium.sh: $runs/tdstp has not finished; run the script again to continue it"
