#!/usr/bin/env bash
# The main job: install, build, and run `winnav demo` on a freshly generated default procedural
# world (world, semantic features, Locality Knowledge, Locality Predictor, the four agents of
# the paper's main table, one results table; 12 minutes on 2 cores), then the rule-based
# agents' R2R and REVERIE tables for the world and, where the real Matterport3D data is at
# ../shared/data/mp3d (or the root given as $1), for it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
W=./build/release/winnav
rm -rf build/demo
$W demo --out build/demo
$W world stats --data build/demo/world
$W baselines --data build/demo/world --split val_unseen
real="${1:-../shared/data/mp3d}"
if [ -d "$real/connectivity" ]; then
  $W baselines --data "$real" --split val_unseen
else
  echo "(no Matterport3D data at $real: skipped the real-data tables)"
fi
