#!/usr/bin/env bash
# A long RL stage for the VLN-BERT pair on Matterport3D R2R (issue 17: the best agent ≥ 48 SR;
# issue 18: WIN + VLN-BERT against VLN-BERT). The 1500-iteration RL stage of
# scripts/mp3d_vlnbert_long.sh was still rising at its last validation (42.7, 42.8, 44.0), so
# this chain gives it three times as long. Per agent, one core each, the two side by side:
#  1. the procedural start: PROC_ITERATIONS (default 6000) teacher-forced iterations on the
#     default procedural world with half of every batch augmented (as
#     scripts/procedural_long_runs.sh, shorter);
#  2. MP3D_ITERATIONS (default 9000) teacher-forced iterations on Matterport3D R2R from its
#     best.pt, cosine lr, validated every 1500 (as scripts/mp3d_procedural_init.sh);
#  3. RL_ITERATIONS (default 4500) of that best.pt with the sampled pass (--rl-weight 1), lr 1e-4
#     cosine, validated every 750.
# Small profile, semantic features at noise 0, seed 0; WIN + VLN-BERT reads the 5x5 predicted
# map (the procedural world's predictor there, MP3D_RUNS/loc5 on Matterport3D). MAX_MINUTES
# stops every train call at a checkpoint; rerunning the script continues where it stopped.
# Writes docs/results/r2r_mp3d_rl_long.json, the curves and the README table.
# Usage: scripts/mp3d_rl_long.sh [RUNS (default ../runs/rl_long)] [MP3D_RUNS (default
# ../runs/mp3d)] [MP3D_ROOT]; WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/rl_long}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
# shellcheck source=scripts/procedural_world_lib.sh
source scripts/procedural_world_lib.sh
procedural_world "$runs/procedural"
P="$runs/procedural"
proc_iterations="${PROC_ITERATIONS:-6000}"
mp3d_iterations="${MP3D_ITERATIONS:-9000}"
rl_iterations="${RL_ITERATIONS:-4500}"

chain() {  # chain AGENT NAME PROC_MAP MP3D_MAP: the three stages of one agent, one core
  local agent="$1" name="$2" proc_map="$3" mp3d_map="$4"
  # shellcheck disable=SC2086
  train "$runs/${name}_proc" --data "$P/world" --features sem --agent "$agent" $proc_map \
    --aug "$P/aug.json" --aug-ratio 0.5 --iterations "$proc_iterations" --validate-every 1500 \
    --lr-schedule cosine --threads 1 --seed 0 > "$runs/${name}_proc.log" 2>&1
  # shellcheck disable=SC2086
  train "$runs/${name}_mp3d" --data "$D" --features "$F" --task r2r --agent "$agent" $mp3d_map \
    --init "$runs/${name}_proc/best.pt" --iterations "$mp3d_iterations" --validate-every 1500 \
    --lr-schedule cosine --threads 1 --seed 0 > "$runs/${name}_mp3d.log" 2>&1
  # shellcheck disable=SC2086
  train "$runs/${name}_rl" --data "$D" --features "$F" --task r2r --agent "$agent" $mp3d_map \
    --init "$runs/${name}_mp3d/best.pt" --iterations "$rl_iterations" --validate-every 750 \
    --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0 > "$runs/${name}_rl.log" 2>&1
}
chain vlnbert vlnbert "" "" &
first=$!
chain win-vlnbert win_vlnbert "--locality $P/loc5" "--locality $mp3d/loc5" &
second=$!
wait "$first"
wait "$second"
finished vlnbert_mp3d vlnbert_rl win_vlnbert_mp3d win_vlnbert_rl

$W results collect --out docs/results/r2r_mp3d_rl_long.json \
  --caption "A long RL stage on Matterport3D R2R: small profile, seed 0, semantic features at noise 0, one core per run; the procedural rows are the starts, scored on the procedural world; $proc_iterations teacher-forced iterations on the procedural world (half augmented), then $mp3d_iterations on Matterport3D from that best.pt (cosine lr), then $rl_iterations of that best.pt with RL at lr 1e-4 cosine (scripts/mp3d_rl_long.sh)" \
  --run "VLN-BERT on the procedural world + augmented 0.5 (the start)=$runs/vlnbert_proc" \
  --run "VLN-BERT, $mp3d_iterations iterations from the procedural start=$runs/vlnbert_mp3d" \
  --run "VLN-BERT, best.pt + $rl_iterations with RL=$runs/vlnbert_rl" \
  --run "WIN + VLN-BERT on the procedural world + augmented 0.5 (the start)=$runs/win_vlnbert_proc" \
  --run "WIN + VLN-BERT (5x5 predicted map), $mp3d_iterations iterations from the procedural start=$runs/win_vlnbert_mp3d" \
  --run "WIN + VLN-BERT (5x5 predicted map), best.pt + $rl_iterations with RL=$runs/win_vlnbert_rl"
for r in vlnbert_mp3d vlnbert_rl win_vlnbert_mp3d win_vlnbert_rl; do
  $W results curves --run "$runs/$r" --out "docs/results/r2r_mp3d_rl_long_$r.png"
done
$W results readme
