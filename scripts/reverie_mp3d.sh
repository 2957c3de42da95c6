#!/usr/bin/env bash
# REVERIE on Matterport3D (issue 19): TD-STP and WIN + STP (the 5x5 Matterport3D predictor of
# scripts/mp3d_procedural_init.sh) with object tokens and the grounding head, small profile,
# semantic features at noise 0, a cosine lr, from scratch, the two agents of a seed side by side
# on one core each: ITERATIONS (default 1500; about 15 min a pair here, 3000 about 30), SEEDS
# (default "0 1 2") and VARIANT from the environment: "tf" (default) teacher forcing, runs in
# RUNS/<iterations>/<agent>/seed<s>; "sf" student forcing (the sampled pass with the history
# teacher at weight 1, no teacher-forcing pass), runs in RUNS/<iterations>-sf/<agent>/seed<s>.
# Every run resumes where a kill stopped it. Then adds every finished run under RUNS to
# docs/results/reverie_mp3d.json (rows of labels not collected again are kept), draws the
# curves and regenerates the README table.
# Usage: [ITERATIONS=N] [SEEDS="0 1 2"] scripts/reverie_mp3d.sh [RUNS (default
# ../runs/reverie_mp3d)] [MP3D_RUNS (default ../runs/mp3d: mp3d_sem.hdf5 and loc5)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
runs="${1:-../runs/reverie_mp3d}"
mp3d="${2:-../runs/mp3d}"
D="${3:-../shared/data/mp3d}"
F="$mp3d/mp3d_sem.hdf5"
mkdir -p "$runs" "$mp3d"
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
[ -f "$mp3d/loc5/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 5 --epochs 2 --threads 1 --out "$mp3d/loc5"
iterations="${ITERATIONS:-1500}"
variant="${VARIANT:-tf}"
recipe="--data $D --features $F --task reverie --iterations $iterations --validate-every 500 --lr-schedule cosine --threads 1"
case "$variant" in
  tf) folder="$iterations" ;;
  sf) folder="$iterations-sf"; recipe="$recipe --il-weight 0 --teacher-weight 1" ;;
  *) echo "reverie_mp3d.sh: VARIANT '$variant' is neither tf nor sf" >&2; exit 2 ;;
esac
train() {  # train RUN ARGS...: a fresh run, or the rest of an interrupted one
  local run="$1"; shift
  if [ -f "$run/report.json" ]; then return; fi
  # shellcheck disable=SC2086
  if [ -f "$run/last.json" ]; then $W train $recipe --out "$run" --resume; else $W train $recipe "$@" --out "$run"; fi
}
seeds="${SEEDS:-0 1 2}"
for s in $seeds; do
  r="$runs/$folder"
  mkdir -p "$r"
  train "$r/tdstp/seed$s" --agent tdstp --seed "$s" > "$r/tdstp_seed$s.log" 2>&1 &
  train "$r/win-stp/seed$s" --agent win-stp --locality "$mp3d/loc5" --seed "$s" > "$r/win-stp_seed$s.log" 2>&1 &
  wait
done
args=()
for r in "$runs"/*/; do
  n=$(basename "$r")
  how="$n iterations"
  case "$n" in *-sf) how="student forcing, ${n%-sf} iterations" ;; esac
  for run in "$r"tdstp/seed*; do if [ -f "$run/report.json" ]; then args+=(--run "TD-STP, $how=$run"); fi; done
  for run in "$r"win-stp/seed*; do
    if [ -f "$run/report.json" ]; then args+=(--run "WIN + STP (5x5 predicted map), $how=$run"); fi
  done
done
$W results collect --keep --out docs/results/reverie_mp3d.json \
  --caption "REVERIE on Matterport3D: small profile, semantic features at noise 0, teacher forcing (student forcing where the row says so) with a cosine lr, 8 instructions per iteration, from scratch, best.pt by val_unseen SPL, one core per run (scripts/reverie_mp3d.sh); RGS and RGSPL from the grounding head; RGS, biggest box: the same trajectories with the stop viewpoint's largest box" \
  "${args[@]}"
$W results curves --run "$runs/$folder/tdstp/seed0" --out "docs/results/reverie_mp3d_tdstp_$folder.png"
$W results curves --run "$runs/$folder/win-stp/seed0" --out "docs/results/reverie_mp3d_winstp_$folder.png"
$W results readme
