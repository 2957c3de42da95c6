#!/usr/bin/env bash
# The paper's map-type ablation with predicted maps (issue 18), on trained WIN runs and no
# retraining: each run's best.pt navigates Matterport3D R2R val_seen and val_unseen again on a
# random map (random types at every cell), the ground-truth cells at random positions
# (random-dir), and the ground-truth map; its own predicted map is the run's report. Runs sharing
# a NAME are seeds (mean ± std). Scores go to OUT/eval_<run folder>_<map>_<split>.json (winnav
# eval --json); RESULTS gets a row per NAME and map, its map field the one navigated, and its
# README table if the README has a block for it. JOBS (default 2) runs that many agent runs at a
# time, one core each; reruns skip the scores already written.
# Usage: scripts/win_map_ablation.sh OUT RESULTS NAME=RUN ...; CAPTION, MP3D_ROOT (default
# ../shared/data/mp3d); WINNAV names another binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
D="${MP3D_ROOT:-../shared/data/mp3d}"
usage="usage: scripts/win_map_ablation.sh OUT RESULTS NAME=RUN ..."
out="${1:?$usage}"
results="${2:?$usage}"
shift 2
[ "$#" -gt 0 ] || { echo "$usage" >&2; exit 2; }
jobs="${JOBS:-2}"
maps=(random random-dir gt)
declare -A said=([random]="random map" [random-dir]="ground-truth cells at random positions" [gt]="ground-truth map")
mkdir -p "$out"
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
declare -A folder=()  # the score files are named by run folder: two runs of one name would share them
for spec in "$@"; do
  run="${spec#*=}"
  [ -f "$run/report.json" ] || { echo "win_map_ablation.sh: $run/report.json: missing (not a finished winnav train run)" >&2; exit 1; }
  f="$(basename "$run")"
  [ -z "${folder[$f]:-}" ] || { echo "win_map_ablation.sh: $run and ${folder[$f]} have the same folder name; give runs of distinct names" >&2; exit 1; }
  folder[$f]="$run"
  for map in "${maps[@]}"; do
    e="$out/eval_${f}_$map"
    for split in val_seen val_unseen; do
      while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n; done
      rescore "$run" "$split" "${e}_$split.preds.json" "${e}_$split.json" --map "$map" &
    done
  done
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n; done
rows=()  # the paper's order: random, ground truth at random positions, predicted, ground truth
for map in random random-dir predicted gt; do
  for spec in "$@"; do
    name="${spec%%=*}" run="${spec#*=}"
    e="$out/eval_$(basename "$run")_$map"
    if [ "$map" = predicted ]; then
      rows+=(--run "$name, its own predicted map=$run")
    else
      rows+=(--rescored "$name, ${said[$map]}=$run:${e}_val_seen.json:${e}_val_unseen.json:$map")
    fi
  done
done
$W results collect --out "$results" \
  --caption "${CAPTION:-WIN runs navigated again on other maps, no retraining (scripts/win_map_ablation.sh)}" \
  "${rows[@]}"
$W results readme
