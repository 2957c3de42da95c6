#!/usr/bin/env bash
# The main job: install, build, generate the built-in procedural world (the default benchmark of
# 60 train / 10 val_unseen / 10 test houses) into build/world, and run every rule-based agent
# on its R2R and REVERIE val_unseen with the official metrics. Where the real Matterport3D data
# is at ../shared/data/mp3d (or the root given as $1), the same tables follow for it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
W=./build/release/winnav
$W world generate --out build/world --seed 0
$W world stats --data build/world
$W baselines --data build/world --split val_unseen
real="${1:-../shared/data/mp3d}"
if [ -d "$real/connectivity" ]; then
  $W baselines --data "$real" --split val_unseen
else
  echo "(no Matterport3D data at $real: skipped the real-data tables)"
fi
