#!/usr/bin/env bash
# Reproduces docs/results/r2r_mp3d_long.json and its README table: longer training on real
# Matterport3D R2R (semantic features at noise 0, small profile, seed 0).
#  1. TD-STP by teacher forcing at a constant lr, 9000 iterations of 8 instructions as two
#     ranks of 4 (one run on both cores; about 70 min here);
#  2. four fine-tunings of its last checkpoint, 1500 iterations each with a cosine decay, one
#     core each: teacher forcing alone, + augmented instructions (half, and a fifth, of each
#     batch), + the sampled pass (A2C and the history teacher);
#  3. VLN-BERT and WIN + VLN-BERT (9x9 predicted map) from scratch, 4500 iterations with the
#     cosine decay, one core each;
#  4. WIN + STP (9x9 predicted map) from scratch, 9000 iterations with the cosine decay, as
#     two ranks of 4 (about 95 min here), then 1500 iterations of its best.pt with the
#     sampled pass (RL) at lr 1e-4, one core (about 50 min).
# Every step resumes: rerunning the script continues a run that --max-minutes or a kill
# stopped, from its last checkpoint. Usage: scripts/mp3d_long_runs.sh [RUNS (default
# ../runs)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
W=./build/release/winnav
runs="${1:-../runs}"
D="${2:-../shared/data/mp3d}"
mkdir -p "$runs"
F="$runs/mp3d_sem.hdf5"
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
[ -s "$runs/aug_mp3d.json" ] || $W augment --data "$D" --out "$runs/aug_mp3d.json" --paths 20000 --seed 1
train() {  # train RUN ARGS...: a fresh run, or the rest of an interrupted one
  local run="$1"; shift
  if [ -f "$run/report.json" ]; then return; fi
  if [ -f "$run/last.json" ]; then $W train --data "$D" --out "$run" --resume "$@"; else $W train --data "$D" --out "$run" "$@"; fi
}
train "$runs/mp3d_tdstp_long" --features "$F" --agent tdstp --iterations 9000 --batch 4 --nproc 2 --validate-every 1500
base="$runs/mp3d_tdstp_long/last.pt"
tune="--features $F --agent tdstp --init $base --iterations 1500 --validate-every 500 --lr-schedule cosine --threads 1"
# shellcheck disable=SC2086
{ train "$runs/il" $tune & train "$runs/aug" $tune --aug "$runs/aug_mp3d.json" --aug-ratio 0.5 & wait; }
# shellcheck disable=SC2086
{ train "$runs/rl" $tune --rl-weight 1 & train "$runs/aug20" $tune --aug "$runs/aug_mp3d.json" --aug-ratio 0.2 & wait; }
[ -f "$runs/loc9/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 9 --epochs 3 --threads 1 --out "$runs/loc9"
scratch="--features $F --iterations 4500 --validate-every 1500 --lr-schedule cosine --threads 1"
# shellcheck disable=SC2086
{ train "$runs/vlnbert" $scratch --agent vlnbert & train "$runs/win_vlnbert" $scratch --agent win-vlnbert --locality "$runs/loc9" & wait; }
train "$runs/mp3d_winstp_cosine" --features "$F" --agent win-stp --locality "$runs/loc9" --iterations 9000 \
  --batch 4 --nproc 2 --validate-every 1500 --lr-schedule cosine
train "$runs/winstp_rl" --features "$F" --agent win-stp --locality "$runs/loc9" --init "$runs/mp3d_winstp_cosine/best.pt" \
  --iterations 1500 --validate-every 500 --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1
$W results collect --out docs/results/r2r_mp3d_long.json \
  --caption "R2R on Matterport3D, semantic features (noise 0), small profile, seed 0; fine-tuning runs start from the base run's iteration 9000 (scripts/mp3d_long_runs.sh)" \
  --run "TD-STP, teacher forcing, constant lr (base)=$runs/mp3d_tdstp_long" \
  --run "base + teacher forcing, cosine lr=$runs/il" \
  --run "base + teacher forcing + RL, cosine lr=$runs/rl" \
  --run "base + teacher forcing + augmented 0.5, cosine lr=$runs/aug" \
  --run "base + teacher forcing + augmented 0.2, cosine lr=$runs/aug20" \
  --run "VLN-BERT, teacher forcing, cosine lr=$runs/vlnbert" \
  --run "WIN + VLN-BERT (9x9 predicted map), teacher forcing, cosine lr=$runs/win_vlnbert" \
  --run "WIN + STP (9x9 predicted map), teacher forcing, cosine lr=$runs/mp3d_winstp_cosine" \
  --run "WIN + STP best.pt + teacher forcing + RL, lr 1e-4 cosine=$runs/winstp_rl"
for r in il rl aug aug20 vlnbert win_vlnbert; do
  $W results curves --run "$runs/$r" --out "docs/results/r2r_mp3d_long_$r.png"
done
$W results curves --run "$runs/mp3d_tdstp_long" --out docs/results/r2r_mp3d_long_base.png
$W results curves --run "$runs/mp3d_winstp_cosine" --out docs/results/r2r_mp3d_long_winstp.png
$W results readme
