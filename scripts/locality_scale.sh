#!/usr/bin/env bash
# The Locality Predictor at scale (issue 18, item 1): trained on a thousand procedural houses
# (exact floor-plan ground truth everywhere), scored on Matterport3D val_unseen as it is and
# after fine-tuning on Matterport3D train (--init), against the predictor trained on
# Matterport3D alone and the one of the default 80-house procedural world. Semantic features,
# seed 0, one core per run, grids 5 and 9 at 0.5 m, the `nearest` ground truth:
#  1. RUNS/world: 999 houses (seed 5: 749 train, 14,864 R2R train paths), semantic features;
#  2. RUNS/loc5, RUNS/loc9: the predictor on it, PROC_EPOCHS (default 3 at 5x5, 2 at 9x9),
#     the 5x5 chain (2-4) on one core and the 9x9 one on the other;
#  3. RUNS/loc5_ft, RUNS/loc9_ft: each fine-tuned on Matterport3D train, 2 epochs;
#     RUNS/loc5_80_ft: the same from the default world's 5x5 predictor (80 houses); at 5x5
#     also 6 epochs (RUNS/loc5_ft6, RUNS/loc5_80_ft6) against 6 on Matterport3D alone
#     (RUNS/loc5_mp3d6), and at 9x9 RUNS/loc9_ft6 against RUNS/loc9_mp3d6;
#  4. every predictor scored on Matterport3D val_unseen (RUNS/eval_*.json, locality eval
#     --json), beside MP3D_RUNS/loc5 and MP3D_RUNS/loc9 (2 epochs on Matterport3D alone: loc5
#     from scripts/mp3d_runs_lib.sh, loc9 trained here when missing);
#  5. docs/results/locality_mp3d_scale.json and its README table.
# Steps already done are skipped. Usage: scripts/locality_scale.sh [RUNS (default
# ../runs/proc1k)] [MP3D_RUNS (default ../runs/mp3d)] [MP3D_ROOT]; PROCEDURAL_RUNS (default
# ../runs/procedural) holds the default world; WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/proc1k}"
proc="${PROCEDURAL_RUNS:-../runs/procedural}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
# shellcheck source=scripts/procedural_world_lib.sh
source scripts/procedural_world_lib.sh
procedural_world "$proc"
world="$runs/world"
[ -f "$world/world.json" ] || $W world generate --out "$world" --houses 999 --seed 5
[ -s "$world/features/sem.hdf5" ] || $W features build --data "$world" --kind semantic --out "$world/features/sem.hdf5"
predictor() {  # predictor RUN ARGS...: a `locality train` run, its rest after a kill, or nothing once done
  local run="$1"; shift
  [ -f "$run/done" ] && return
  if [ -f "$run/last.json" ]; then
    local data="" previous=""
    for a in "$@"; do [ "$previous" = --data ] && data="$a"; previous="$a"; done
    $W locality train --data "$data" --resume --out "$run"
  else
    $W locality train --threads 1 --seed 0 "$@" --out "$run"
  fi
  touch "$run/done"
}
score() {  # score NAME RUN: RUN's predictor on Matterport3D val_unseen into RUNS/eval_NAME.json
  [ -s "$runs/eval_$1.json" ] || $W locality eval --data "$D" --run "$2" --features "$F" --json > "$runs/eval_$1.json"
}
grid5() {  # the 5x5 predictors, one core
  predictor "$runs/loc5" --data "$world" --features sem --grid 5 --epochs "${PROC_EPOCHS:-3}"
  predictor "$runs/loc5_ft" --data "$D" --features "$F" --grid 5 --epochs 2 --init "$runs/loc5/best.pt"
  predictor "$runs/loc5_80_ft" --data "$D" --features "$F" --grid 5 --epochs 2 --init "$proc/loc5/best.pt"
  # The same at 6 Matterport3D epochs, where the Matterport3D-only predictor has flattened.
  predictor "$runs/loc5_mp3d6" --data "$D" --features "$F" --grid 5 --epochs 6
  predictor "$runs/loc5_ft6" --data "$D" --features "$F" --grid 5 --epochs 6 --init "$runs/loc5/best.pt"
  predictor "$runs/loc5_80_ft6" --data "$D" --features "$F" --grid 5 --epochs 6 --init "$proc/loc5/best.pt"
  score mp3d5 "$mp3d/loc5" && score proc80_5 "$proc/loc5" && score proc1k5 "$runs/loc5" &&
    score ft5 "$runs/loc5_ft" && score ft80_5 "$runs/loc5_80_ft" && score mp3d5_6 "$runs/loc5_mp3d6" &&
    score ft5_6 "$runs/loc5_ft6" && score ft80_5_6 "$runs/loc5_80_ft6"
}
grid9() {  # the 9x9 predictors, the other core
  predictor "$runs/loc9" --data "$world" --features sem --grid 9 --epochs "${PROC_EPOCHS:-2}"
  [ -f "$mp3d/loc9/best.pt" ] || predictor "$mp3d/loc9" --data "$D" --features "$F" --grid 9 --epochs 2
  predictor "$runs/loc9_ft" --data "$D" --features "$F" --grid 9 --epochs 2 --init "$runs/loc9/best.pt"
  predictor "$runs/loc9_mp3d6" --data "$D" --features "$F" --grid 9 --epochs 6
  predictor "$runs/loc9_ft6" --data "$D" --features "$F" --grid 9 --epochs 6 --init "$runs/loc9/best.pt"
  score mp3d9 "$mp3d/loc9" && score proc1k9 "$runs/loc9" && score ft9 "$runs/loc9_ft" &&
    score mp3d9_6 "$runs/loc9_mp3d6" && score ft9_6 "$runs/loc9_ft6"
}
grid5 > "$runs/grid5.log" 2>&1 &
grid9 > "$runs/grid9.log" 2>&1 &
wait
for e in mp3d5 proc80_5 proc1k5 ft5 ft80_5 mp3d5_6 ft5_6 ft80_5_6 mp3d9 proc1k9 ft9 mp3d9_6 ft9_6; do
  [ -s "$runs/eval_$e.json" ] || { echo "locality_scale.sh: $runs/eval_$e.json is missing (see $runs/grid5.log, $runs/grid9.log); run the script again" >&2; exit 1; }
done
$W results collect --out docs/results/locality_mp3d_scale.json \
  --caption "The Locality Predictor on Matterport3D val_unseen by what it trained on: semantic features, seed 0, one core, 0.5 m cells, nearest ground truth; fine-tuned rows start from the procedural predictor above them (scripts/locality_scale.sh)" \
  --locality "Matterport3D train, 2 epochs=$runs/eval_mp3d5.json" \
  --locality "80 procedural houses, 4 epochs=$runs/eval_proc80_5.json" \
  --locality "80 procedural houses, then Matterport3D 2 epochs=$runs/eval_ft80_5.json" \
  --locality "999 procedural houses, 3 epochs=$runs/eval_proc1k5.json" \
  --locality "999 procedural houses, then Matterport3D 2 epochs=$runs/eval_ft5.json" \
  --locality "Matterport3D train, 6 epochs=$runs/eval_mp3d5_6.json" \
  --locality "80 procedural houses, then Matterport3D 6 epochs=$runs/eval_ft80_5_6.json" \
  --locality "999 procedural houses, then Matterport3D 6 epochs=$runs/eval_ft5_6.json" \
  --locality "Matterport3D train, 2 epochs=$runs/eval_mp3d9.json" \
  --locality "999 procedural houses, 2 epochs=$runs/eval_proc1k9.json" \
  --locality "999 procedural houses, then Matterport3D 2 epochs=$runs/eval_ft9.json" \
  --locality "Matterport3D train, 6 epochs=$runs/eval_mp3d9_6.json" \
  --locality "999 procedural houses, then Matterport3D 6 epochs=$runs/eval_ft9_6.json"
$W results readme
