#!/usr/bin/env bash
# The main job: install, build, then run every rule-based agent on R2R and REVERIE val_unseen
# of the real Matterport3D data (../shared/data/mp3d, or the root given as $1) and print the
# official metric tables. (Once the procedural world lands it becomes the default world.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
data="${1:-../shared/data/mp3d}"
./build/release/winnav baselines --data "$data" --split val_unseen
