#!/usr/bin/env bash
# A long RL stage for an agent pair on Matterport3D R2R (issue 17: the best agent ≥ 48 SR;
# issue 18: the WIN agent against its baseline): PAIR=vlnbert (default: VLN-BERT and WIN +
# VLN-BERT) or PAIR=stp (TD-STP and WIN + STP, about twice as slow per iteration). The
# 1500-iteration RL stage of scripts/mp3d_vlnbert_long.sh was still rising at its last
# validation (42.7, 42.8, 44.0), so this chain gives it three times as long. Per agent, one core
# each, the two side by side:
#  1. the procedural start: PROC_ITERATIONS (default 6000) teacher-forced iterations on the
#     default procedural world with half of every batch augmented (as
#     scripts/procedural_long_runs.sh, shorter);
#  2. MP3D_ITERATIONS (default 9000) teacher-forced iterations on Matterport3D R2R from its
#     best.pt, cosine lr, validated every 1500 (as scripts/mp3d_procedural_init.sh);
#  3. RL_ITERATIONS (default 4500) of that best.pt with the sampled pass (--rl-weight 1), lr 1e-4
#     cosine, validated every 750;
#  4. with RL2_ITERATIONS > 0 (default 0), that many more RL iterations of stage 3's best.pt at
#     half its lr (5e-5, cosine), for a stage 3 whose val_unseen SPL was still rising at its end.
# PROC_INIT_FROM=DIR starts each agent's procedural stage from DIR/NAME_proc/best.pt (an earlier
# chain's RUNS: a second procedural stage, warm-restarted at the full lr) and TAG=T names the
# results <name>_T.json, so that chain and this one keep their own tables.
# Small profile, semantic features at noise 0, seed 0; the WIN agent reads the 5x5 predicted
# map (the procedural world's predictor there, MP3D_RUNS/loc5 on Matterport3D). MAX_MINUTES
# stops every train call at a checkpoint; rerunning the script continues where it stopped. Logs:
# RUNS/NAME_{proc,mp3d,rl}.log, appended to by every rerun.
# Writes docs/results/r2r_mp3d_rl_long.json (PAIR=stp: r2r_mp3d_rl_long_stp.json), the curves,
# the README table and docs/analysis/<that name>_by_length_<agent>.json (SR by path length).
# Usage: scripts/mp3d_rl_long.sh [RUNS (default ../runs/rl_long)] [MP3D_RUNS (default
# ../runs/mp3d)] [MP3D_ROOT]; WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/rl_long}"
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_rl_long
results="$results${TAG:+_$TAG}"
start_note="the start"
if [ -n "${PROC_INIT_FROM:-}" ]; then
  for r in "$b" "$w"; do
    [ -f "$PROC_INIT_FROM/${r}_proc/best.pt" ] || { echo "$(basename "$0"): PROC_INIT_FROM: $PROC_INIT_FROM/${r}_proc/best.pt does not exist" >&2; exit 1; }
  done
  start_note="the start, from the procedural best.pt of $(basename "$PROC_INIT_FROM")"
fi
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
# shellcheck source=scripts/procedural_world_lib.sh
source scripts/procedural_world_lib.sh
procedural_world "$runs/procedural"
P="$runs/procedural"
proc_iterations="${PROC_ITERATIONS:-6000}"
mp3d_iterations="${MP3D_ITERATIONS:-9000}"
rl_iterations="${RL_ITERATIONS:-4500}"
rl2_iterations="${RL2_ITERATIONS:-0}"

chain() {  # chain AGENT NAME PROC_MAP MP3D_MAP: the stages of one agent, one core
  local agent="$1" name="$2" proc_map="$3" mp3d_map="$4" proc_init=""
  [ -z "${PROC_INIT_FROM:-}" ] || proc_init="--init $PROC_INIT_FROM/${name}_proc/best.pt"
  # shellcheck disable=SC2086
  train "$runs/${name}_proc" --data "$P/world" --features sem --agent "$agent" $proc_map $proc_init \
    --aug "$P/aug.json" --aug-ratio 0.5 --iterations "$proc_iterations" --validate-every 1500 \
    --lr-schedule cosine --threads 1 --seed 0 >> "$runs/${name}_proc.log" 2>&1
  [ -f "$runs/${name}_proc/report.json" ] || return 0  # stopped by MAX_MINUTES: rerun to continue
  # shellcheck disable=SC2086
  train "$runs/${name}_mp3d" --data "$D" --features "$F" --task r2r --agent "$agent" $mp3d_map \
    --init "$runs/${name}_proc/best.pt" --iterations "$mp3d_iterations" --validate-every 1500 \
    --lr-schedule cosine --threads 1 --seed 0 >> "$runs/${name}_mp3d.log" 2>&1
  [ -f "$runs/${name}_mp3d/report.json" ] || return 0
  # shellcheck disable=SC2086
  train "$runs/${name}_rl" --data "$D" --features "$F" --task r2r --agent "$agent" $mp3d_map \
    --init "$runs/${name}_mp3d/best.pt" --iterations "$rl_iterations" --validate-every 750 \
    --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0 >> "$runs/${name}_rl.log" 2>&1
  [ "$rl2_iterations" -gt 0 ] && [ -f "$runs/${name}_rl/report.json" ] || return 0
  # shellcheck disable=SC2086
  train "$runs/${name}_rl2" --data "$D" --features "$F" --task r2r --agent "$agent" $mp3d_map \
    --init "$runs/${name}_rl/best.pt" --iterations "$rl2_iterations" --validate-every 750 \
    --lr 5e-5 --lr-schedule cosine --rl-weight 1 --threads 1 --seed 0 >> "$runs/${name}_rl2.log" 2>&1
}
chain "$base" "$b" "" "" &
first=$!
chain "$win" "$w" "--locality $P/loc5" "--locality $mp3d/loc5" &
second=$!
wait "$first"
wait "$second"
finished "${b}_mp3d" "${b}_rl" "${w}_mp3d" "${w}_rl"
rl2_runs=() rl2_caption=""  # stage 4's rows
if [ "$rl2_iterations" -gt 0 ]; then
  finished "${b}_rl2" "${w}_rl2"
  rl2_runs=(--run "$base_label, RL best.pt + $rl2_iterations with RL at lr 5e-5=$runs/${b}_rl2"
            --run "$win_label (5x5 predicted map), RL best.pt + $rl2_iterations with RL at lr 5e-5=$runs/${w}_rl2")
  rl2_caption=", then $rl2_iterations more of that best.pt at lr 5e-5 cosine"
fi

$W results collect --out "docs/results/$results.json" \
  --caption "A long RL stage on Matterport3D R2R: small profile, seed 0, semantic features at noise 0, one core per run; the procedural rows are the starts, scored on the procedural world; $proc_iterations teacher-forced iterations on the procedural world (half augmented${PROC_INIT_FROM:+, from the best.pt of an earlier such stage}), then $mp3d_iterations on Matterport3D from that best.pt (cosine lr), then $rl_iterations of that best.pt with RL at lr 1e-4 cosine$rl2_caption (scripts/mp3d_rl_long.sh)" \
  --run "$base_label on the procedural world + augmented 0.5 ($start_note)=$runs/${b}_proc" \
  --run "$base_label, $mp3d_iterations iterations from the procedural start=$runs/${b}_mp3d" \
  --run "$base_label, best.pt + $rl_iterations with RL=$runs/${b}_rl" \
  --run "$win_label on the procedural world + augmented 0.5 ($start_note)=$runs/${w}_proc" \
  --run "$win_label (5x5 predicted map), $mp3d_iterations iterations from the procedural start=$runs/${w}_mp3d" \
  --run "$win_label (5x5 predicted map), best.pt + $rl_iterations with RL=$runs/${w}_rl" "${rl2_runs[@]}"
curves=("${b}_mp3d" "${b}_rl" "${w}_mp3d" "${w}_rl")
[ "$rl2_iterations" -eq 0 ] || curves+=("${b}_rl2" "${w}_rl2")
for r in "${curves[@]}"; do
  $W results curves --run "$runs/$r" --out "docs/results/${results}_$r.png"
done
$W results readme
# SR by path length, val_seen at val_unseen's lengths (scripts/sr_by_length.py), for each stage 3
# best.pt; the per-episode files stay in RUN/by_length.
mkdir -p docs/analysis
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
for r in "${b}_rl" "${w}_rl"; do
  for split in val_seen val_unseen; do per_episode "$runs/$r" "$split" "$runs/$r/by_length/$split"; done
  python3 scripts/sr_by_length.py --data "$D" --seen "$runs/$r/by_length/val_seen.jsonl" \
    --unseen "$runs/$r/by_length/val_unseen.jsonl" --json > "docs/analysis/${results}_by_length_${r%_rl}.json"
done
