#!/usr/bin/env bash
# Matterport3D R2R from a procedural start (issue 17): VLN-BERT (small profile, seed 0, semantic
# features at noise 0) trained for 4500 iterations of teacher forcing with a cosine lr, exactly
# the VLN-BERT row of scripts/mp3d_long_runs.sh, but started (--init) from the best.pt of the
# procedural-world runs of scripts/procedural_long_runs.sh: with and without augmented
# instructions there. The two runs go side by side, one core each (about 13 min here). Then
# writes docs/results/r2r_mp3d_procedural_init.json and the README table.
# Usage: scripts/mp3d_procedural_init.sh [PROCEDURAL_RUNS (default ../runs/procedural)] [RUNS
# (default ../runs/mp3d)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
proc="${1:-../runs/procedural}"
runs="${2:-../runs/mp3d}"
D="${3:-../shared/data/mp3d}"
for r in vlnbert vlnbert_aug; do
  [ -f "$proc/$r/best.pt" ] || { echo "no $proc/$r/best.pt: run scripts/procedural_long_runs.sh $proc first"; exit 1; }
done
mkdir -p "$runs"
F="$runs/mp3d_sem.hdf5"
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
recipe="--data $D --features $F --agent vlnbert --iterations 4500 --validate-every 1500 --lr-schedule cosine --threads 1"
train() {  # train RUN INIT: a fresh run, or the rest of an interrupted one
  if [ -f "$1/report.json" ]; then return; fi
  # shellcheck disable=SC2086
  if [ -f "$1/last.json" ]; then $W train $recipe --out "$1" --resume; else $W train $recipe --init "$2" --out "$1"; fi
}
{ train "$runs/vlnbert_from_proc_aug" "$proc/vlnbert_aug/best.pt" & train "$runs/vlnbert_from_proc" "$proc/vlnbert/best.pt" & wait; }
$W results collect --out docs/results/r2r_mp3d_procedural_init.json \
  --caption "R2R on Matterport3D, VLN-BERT (small profile, seed 0, semantic features at noise 0), 4500 iterations of teacher forcing with a cosine lr, started from a procedural-world run's best.pt (scripts/mp3d_procedural_init.sh); the same recipe from scratch is the VLN-BERT row of the table above: 36.1 / 34.0 val_unseen" \
  --run "VLN-BERT from procedural VLN-BERT + augmented 0.5 (62 % SR there)=$runs/vlnbert_from_proc_aug" \
  --run "VLN-BERT from procedural VLN-BERT (48 % SR there)=$runs/vlnbert_from_proc"
$W results curves --run "$runs/vlnbert_from_proc_aug" --out docs/results/r2r_mp3d_procedural_init_aug.png
$W results curves --run "$runs/vlnbert_from_proc" --out docs/results/r2r_mp3d_procedural_init.png
$W results readme
