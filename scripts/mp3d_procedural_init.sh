#!/usr/bin/env bash
# Matterport3D R2R from a procedural start (issue 17), small profile, seed 0, semantic features
# at noise 0, teacher forcing with a cosine lr, one core per run, every run started (--init)
# from the best.pt of a procedural-world run of scripts/procedural_long_runs.sh:
#  1. VLN-BERT for 4500 iterations (the VLN-BERT row of scripts/mp3d_long_runs.sh) from the
#     procedural VLN-BERT with and without augmented instructions there, side by side (about
#     13 min here);
#  2. VLN-BERT for 9000 iterations from the augmented one (about 26 min), beside a 5x5 Locality
#     Predictor for Matterport3D (2 epochs, 1.5 min) and WIN + VLN-BERT on its predicted map for
#     4500 iterations from the procedural WIN + VLN-BERT with augmented instructions (about
#     15 min);
#  3. the control: WIN + VLN-BERT on the same predictor from scratch (about 15 min).
# Every run resumes where --max-minutes or a kill stopped it. Then writes
# docs/results/r2r_mp3d_procedural_init.json, the curves and the README table.
# Usage: scripts/mp3d_procedural_init.sh [PROCEDURAL_RUNS (default ../runs/procedural)] [RUNS
# (default ../runs/mp3d)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
proc="${1:-../runs/procedural}"
runs="${2:-../runs/mp3d}"
D="${3:-../shared/data/mp3d}"
for r in vlnbert vlnbert_aug win_vlnbert_aug; do
  [ -f "$proc/$r/best.pt" ] || { echo "no $proc/$r/best.pt: run scripts/procedural_long_runs.sh $proc first"; exit 1; }
done
mkdir -p "$runs"
F="$runs/mp3d_sem.hdf5"
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
recipe="--data $D --features $F --validate-every 1500 --lr-schedule cosine --threads 1"
train() {  # train RUN INIT ARGS...: a fresh run, or the rest of an interrupted one
  local run="$1" init="$2"; shift 2
  if [ -f "$run/report.json" ]; then return; fi
  # shellcheck disable=SC2086
  if [ -f "$run/last.json" ]; then $W train $recipe --out "$run" --resume; else $W train $recipe "$@" --init "$init" --out "$run"; fi
}
{ train "$runs/vlnbert_from_proc_aug" "$proc/vlnbert_aug/best.pt" --agent vlnbert --iterations 4500 &
  train "$runs/vlnbert_from_proc" "$proc/vlnbert/best.pt" --agent vlnbert --iterations 4500 & wait; }
[ -f "$runs/loc5/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 5 --epochs 2 --threads 1 --out "$runs/loc5"
{ train "$runs/vlnbert_from_proc_aug_9000" "$proc/vlnbert_aug/best.pt" --agent vlnbert --iterations 9000 &
  train "$runs/win_vlnbert_from_proc_aug" "$proc/win_vlnbert_aug/best.pt" --agent win-vlnbert --locality "$runs/loc5" \
    --iterations 4500 & wait; }
scratch="$runs/win_vlnbert_scratch_loc5"
if [ ! -f "$scratch/report.json" ]; then
  # shellcheck disable=SC2086
  if [ -f "$scratch/last.json" ]; then $W train $recipe --out "$scratch" --resume
  else $W train $recipe --agent win-vlnbert --locality "$runs/loc5" --iterations 4500 --out "$scratch"; fi
fi
$W results collect --out docs/results/r2r_mp3d_procedural_init.json \
  --caption "R2R on Matterport3D from a procedural start: small profile, seed 0, semantic features at noise 0, teacher forcing with a cosine lr, each run started from a procedural-world run's best.pt (scripts/mp3d_procedural_init.sh); from scratch the same 4500-iteration recipe gave VLN-BERT 36.1 / 34.0 and WIN + VLN-BERT (9x9 map) 34.7 / 32.7 val_unseen SR / SPL (table above)" \
  --run "VLN-BERT from procedural VLN-BERT + augmented 0.5 (62 % SR there)=$runs/vlnbert_from_proc_aug" \
  --run "VLN-BERT from procedural VLN-BERT (48 % SR there)=$runs/vlnbert_from_proc" \
  --run "VLN-BERT from procedural VLN-BERT + augmented 0.5, 9000 iterations=$runs/vlnbert_from_proc_aug_9000" \
  --run "WIN + VLN-BERT (5x5 predicted map) from procedural WIN + VLN-BERT + augmented 0.5 (62 % there)=$runs/win_vlnbert_from_proc_aug" \
  --run "WIN + VLN-BERT (5x5 predicted map) from scratch (the control)=$scratch"
$W results curves --run "$runs/vlnbert_from_proc_aug" --out docs/results/r2r_mp3d_procedural_init_aug.png
$W results curves --run "$runs/vlnbert_from_proc" --out docs/results/r2r_mp3d_procedural_init.png
$W results curves --run "$runs/vlnbert_from_proc_aug_9000" --out docs/results/r2r_mp3d_procedural_init_aug_9000.png
$W results curves --run "$runs/win_vlnbert_from_proc_aug" --out docs/results/r2r_mp3d_procedural_init_win_aug.png
$W results curves --run "$scratch" --out docs/results/r2r_mp3d_procedural_init_win_scratch.png
$W results readme
