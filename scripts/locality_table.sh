#!/usr/bin/env bash
# The Locality Predictor's results table (issue: Locality Predictor): trains the predictor on
# the default procedural world with semantic and with CNN features and on Matterport3D with
# semantic features, prints val_unseen accuracy / hidden-cell accuracy / mIoU of the predictor
# and of the prior-only and visible-only references for each, then the grid sizes 3, 5, 7, 9
# at 0.5 m on the procedural world (semantic features).
# Usage: scripts/locality_table.sh [WORLD_DIR (default build/world)] [MP3D_ROOT]
# Assumes the release build (scripts/build.sh); generates the world and the CNN if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
world="${1:-build/world}"
mp3d="${2:-../shared/data/mp3d}"
runs="$world/locality"
[ -f "$world/world.json" ] || $W world generate --out "$world" --seed 0
[ -f "$world/features/sem.hdf5" ] || $W features build --data "$world" --kind semantic --out "$world/features/sem.hdf5"
[ -f "$world/models/cnn.pt" ] || $W features train-cnn --data "$world" --out "$world/models/cnn.pt"
[ -f "$world/features/cnn.hdf5" ] || $W features build --data "$world" --kind cnn --out "$world/features/cnn.hdf5"
echo "== procedural world, semantic features"
$W locality train --data "$world" --features sem --out "$runs/sem"
echo "== procedural world, CNN features"
$W locality train --data "$world" --features cnn --out "$runs/cnn"
if [ -d "$mp3d/connectivity" ]; then
  mkdir -p "$runs/mp3d"
  [ -f "$runs/mp3d/sem.hdf5" ] || $W features build --data "$mp3d" --kind semantic --out "$runs/mp3d/sem.hdf5"
  echo "== Matterport3D, semantic features"
  $W locality train --data "$mp3d" --features "$runs/mp3d/sem.hdf5" --out "$runs/mp3d/run" --epochs 6
else
  echo "(no Matterport3D data at $mp3d: skipped)"
fi
echo "== grid sizes, procedural world, semantic features"
$W locality train --data "$world" --features sem --grids 3,5,7,9 --cell 0.5 --out "$runs/grids"
