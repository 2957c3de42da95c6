#!/usr/bin/env bash
# Matterport3D R2R from a procedural start for the STP agents (issues 17 and 18), the STP half
# of scripts/mp3d_procedural_init.sh: small profile, seed 0, semantic features at noise 0,
# teacher forcing with a cosine lr, one core per run, the two agents side by side:
#  1. TD-STP and WIN + STP (the procedural world's 5x5 predictor) on the default procedural
#     world, PROC_ITERATIONS (default 6000) iterations, half of every batch from its augmented
#     paths (about 45 min here);
#  2. each on Matterport3D R2R from its procedural best.pt (--init), ITERATIONS (default 7500)
#     iterations, WIN + STP on the 5x5 Matterport3D predictor (2 epochs) of
#     scripts/mp3d_runs_lib.sh (about 50 min here with the cores to itself);
#  3. each Matterport3D best.pt fine-tuned with the sampled pass (A2C and the history teacher,
#     --rl-weight 1), RL_ITERATIONS (default 1500) iterations at lr 1e-4 with the cosine decay
#     (about 60 min here).
# Every run resumes: rerunning the script continues one that MAX_MINUTES (minutes per call)
# or a kill stopped. Then writes docs/results/r2r_mp3d_procedural_init_stp.json (the
# Matterport3D runs and their procedural starts), the curves and the README table.
# Usage: scripts/mp3d_procedural_init_stp.sh [RUNS (default ../runs/mp3d_stp)] [MP3D_RUNS
# (default ../runs/mp3d)] [MP3D_ROOT]; PROCEDURAL_RUNS (default ../runs/procedural) holds the
# world. WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/mp3d_stp}"
proc="${PROCEDURAL_RUNS:-../runs/procedural}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
# shellcheck source=scripts/procedural_world_lib.sh
source scripts/procedural_world_lib.sh
procedural_world "$proc"
recipe=(--validate-every 1500 --lr-schedule cosine --threads 1 --seed 0)
pd=(--data "$proc/world" --features sem --locality "$proc/loc5" --iterations "${PROC_ITERATIONS:-6000}"
  --aug "$proc/aug.json" --aug-ratio 0.5)
md=(--data "$D" --features "$F" --iterations "${ITERATIONS:-7500}")
stage() {  # stage AGENT: the procedural run, then the Matterport3D one from its best.pt
  local a="$1" loc=()
  [ "$a" = win-stp ] && loc=(--locality "$mp3d/loc5")
  train "$runs/proc_$a" "${recipe[@]}" "${pd[@]}" --agent "$a" || return
  train "$runs/$a" "${recipe[@]}" "${md[@]}" "${loc[@]}" --agent "$a" --init "$runs/proc_$a/best.pt" || return
  train "$runs/${a}_rl" --data "$D" --features "$F" --iterations "${RL_ITERATIONS:-1500}" --validate-every 500 \
    --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0 "${loc[@]}" --agent "$a" --init "$runs/$a/best.pt"
}
stage tdstp >> "$runs/tdstp.log" 2>&1 &
stage win-stp >> "$runs/win-stp.log" 2>&1 &
wait
finished tdstp win-stp tdstp_rl win-stp_rl
$W results collect --out docs/results/r2r_mp3d_procedural_init_stp.json \
  --caption "The STP agents on Matterport3D R2R from a procedural start: small profile, seed 0, semantic features at noise 0, teacher forcing with a cosine lr, one core each; the procedural rows are the starts, scored on the procedural world (scripts/mp3d_procedural_init_stp.sh)" \
  --run "TD-STP on the procedural world + augmented 0.5 (the start)=$runs/proc_tdstp" \
  --run "WIN + STP on the procedural world + augmented 0.5 (the start)=$runs/proc_win-stp" \
  --run "TD-STP from its procedural start=$runs/tdstp" \
  --run "WIN + STP (5x5 predicted map) from its procedural start=$runs/win-stp" \
  --run "TD-STP from its procedural start, best.pt + RL, lr 1e-4 cosine=$runs/tdstp_rl" \
  --run "WIN + STP from its procedural start, best.pt + RL, lr 1e-4 cosine=$runs/win-stp_rl"
for a in tdstp win-stp; do
  $W results curves --run "$runs/proc_$a" --out "docs/results/r2r_mp3d_procedural_init_stp_proc_$a.png"
  $W results curves --run "$runs/$a" --out "docs/results/r2r_mp3d_procedural_init_stp_$a.png"
  $W results curves --run "$runs/${a}_rl" --out "docs/results/r2r_mp3d_procedural_init_stp_${a}_rl.png"
done
$W results readme
