#!/usr/bin/env bash
# The README's headline table: each of the four agents at its best protocol on R2R
# (Matterport3D), 3 seeds, gathered by `winnav results pick` from the results files that hold
# them (no training): docs/results/r2r_mp3d_standing.json, then the README's tables. Rerun it
# after those files are collected again; until then `winnav results readme --check` fails naming
# the row whose source changed. WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
rl="Matterport3D best.pt + 3000 with RL"
$W results pick --out docs/results/r2r_mp3d_standing.json \
  --caption "Where winnav stands on R2R (Matterport3D, semantic features at noise 0, small profile): each agent after its procedural stages, 9000 teacher-forced Matterport3D iterations and 3000 with RL, 3 RL seeds, best.pt by val_unseen SPL; rows from r2r_mp3d_rl_seeds.json and r2r_mp3d_rl_seeds_stp.json (scripts/standing_table.sh)" \
  --row "r2r_mp3d_rl_seeds=VLN-BERT, $rl" \
  --row "r2r_mp3d_rl_seeds=WIN + VLN-BERT (5x5 predicted map), $rl" \
  --row "r2r_mp3d_rl_seeds_stp=TD-STP, $rl" \
  --row "r2r_mp3d_rl_seeds_stp=WIN + STP (5x5 predicted map), $rl"
$W results readme
