#!/usr/bin/env bash
# The paper's grid sweep with predicted maps (issue 18): the WIN agent of a pair (PAIR=vlnbert,
# default: WIN + VLN-BERT; PAIR=stp: WIN + STP) trained and scored with the g x g Locality
# Predictor for each g in GRIDS (default "3 5 7 9"), cells of 0.5 m. Per grid:
#  - the Matterport3D predictor MP3D_RUNS/loc<g> (2 epochs; one already there is kept);
#  - the Matterport3D stage of scripts/mp3d_rl_long.sh's second-procedural-stage chain (TAG=restart)
#    with that predictor: 9000 teacher-forced iterations, cosine lr, from the chain's procedural
#    best.pt (whose procedural stage read the procedural 5x5 map);
#  - its RL stage with seeds 0..SEEDS-1 (default SEEDS=3): 3000 iterations of that best.pt,
#    --rl-weight 1, lr 1e-4 cosine, validated every 750.
# The 5x5 rows are the chain's own runs and scripts/rl_stage_seeds.sh's seeds, so g = 5 costs
# nothing here. One core per run, JOBS (default 2) at a time; an RL stage starts once its grid's
# Matterport3D stage has finished. MAX_MINUTES stops every run at a checkpoint and a rerun
# continues it. Writes docs/results/r2r_mp3d_win_grid_sweep.json (PAIR=stp: ..._stp.json; one
# row per grid, mean ± std over the seeds, with the baseline's seeds for reference), the
# predictors' scores on Matterport3D val_unseen into ..._predictors.json, the README tables and
# an HTML report of both files and the runs (OUT/report/index.html).
# Usage: scripts/win_grid_sweep.sh [CHAIN (default ../runs/rl_restart, PAIR=stp:
# ../runs/rl_restart_stp)] [SEEDS_RUNS (scripts/rl_stage_seeds.sh's OUT, default ../runs/rl_seeds)]
# [OUT (default ../runs/grid_sweep)] [MP3D_RUNS (default ../runs/mp3d)] [MP3D_ROOT];
# WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_win_grid_sweep
chain="${1:-../runs/rl_restart${chain_pair:+_stp}}"
seeds_runs="${2:-../runs/rl_seeds}"
runs="${3:-../runs/grid_sweep}"
seeds="${SEEDS:-3}"
jobs="${JOBS:-2}"
read -r -a grids <<< "${GRIDS:-3 5 7 9}"
for g in "${grids[@]}"; do
  [[ "$g" =~ ^[0-9]*[13579]$ ]] || { echo "win_grid_sweep.sh: GRIDS: '$g' is not an odd grid size" >&2; exit 1; }
done
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh "$runs" "${4:-../runs/mp3d}" "${5:-../shared/data/mp3d}"
for r in "${b}_rl" "${w}_proc" "${w}_mp3d" "${w}_rl"; do
  [ -f "$chain/$r/report.json" ] || { echo "win_grid_sweep.sh: $chain/$r/report.json: missing (run ${chain_pair}PROC_INIT_FROM=../runs/rl_long TAG=restart RL_ITERATIONS=3000 bash scripts/mp3d_rl_long.sh $chain first)" >&2; exit 1; }
done
require_seeds "$seeds"

mp3d_run() { if [ "$1" = 5 ]; then echo "$chain/${w}_mp3d"; else echo "$runs/${w}_g$1_mp3d"; fi; }
rl_run() {  # rl_run GRID SEED
  if [ "$1" != 5 ]; then echo "$runs/${w}_g$1_rl_seed$2"; else seed_run "$w" "$2"; fi
}
for g in "${grids[@]}"; do
  [ -f "$mp3d/loc$g/best.pt" ] || $W locality train --data "$D" --features "$F" --grid "$g" --epochs 2 --threads 1 --out "$mp3d/loc$g" >> "$runs/loc$g.log" 2>&1
done
task() {  # task mp3d GRID | task rl GRID SEED: one run, one core
  local g="$2" run
  if [ "$1" = mp3d ]; then
    run="$(mp3d_run "$g")"
    train "$run" --data "$D" --features "$F" --task r2r --agent "$win" --locality "$mp3d/loc$g" \
      --init "$chain/${w}_proc/best.pt" --iterations 9000 --validate-every 1500 \
      --lr-schedule cosine --threads 1 --seed 0 >> "$run.log" 2>&1
  else
    run="$(rl_run "$g" "$3")"
    train "$run" --data "$D" --features "$F" --task r2r --agent "$win" --locality "$mp3d/loc$g" \
      --init "$(mp3d_run "$g")/best.pt" --iterations 3000 --validate-every 750 \
      --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed "$3" >> "$run.log" 2>&1
  fi
}
ready() {  # ready TASK: whether TASK's inputs are there (an RL stage needs its grid's best.pt)
  local kind grid rest
  read -r kind grid rest <<< "$1"
  [ "$kind" = mp3d ] || [ -f "$(mp3d_run "$grid")/report.json" ]
}
# Every run still to do, Matterport3D stages first; a pool of JOBS takes the first ready one.
todo=()
for g in "${grids[@]}"; do [ -f "$(mp3d_run "$g")/report.json" ] || todo+=("mp3d $g"); done
for ((s = 0; s < seeds; s++)); do
  for g in "${grids[@]}"; do [ -f "$(rl_run "$g" "$s")/report.json" ] || todo+=("rl $g $s"); done
done
declare -A started=()
while :; do
  next=""
  for t in "${todo[@]}"; do
    if [ -z "${started[$t]:-}" ] && ready "$t"; then next="$t"; break; fi
  done
  if [ -z "$next" ]; then  # nothing ready: wait for a run, or stop when none is left running
    [ "$(jobs -rp | wc -l)" -gt 0 ] || break
    wait -n || true
    continue
  fi
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  started[$next]=1
  # shellcheck disable=SC2086
  task $next &
done
done_runs=()
for g in "${grids[@]}"; do
  done_runs+=("$(mp3d_run "$g")")
  for ((s = 0; s < seeds; s++)); do done_runs+=("$(rl_run "$g" "$s")"); done
done
for r in "${done_runs[@]}"; do
  [ -f "$r/report.json" ] || { echo "win_grid_sweep.sh: $r has not finished (see $r.log); run the script again to continue it" >&2; exit 1; }
done

rows=()
for ((s = 0; s < seeds; s++)); do rows+=(--run "$base_label (no map), Matterport3D best.pt + 3000 with RL=$(seed_run "$b" "$s")"); done
predictors=()
for g in "${grids[@]}"; do
  for ((s = 0; s < seeds; s++)); do
    rows+=(--run "$win_label, ${g}x$g predicted map, Matterport3D best.pt + 3000 with RL=$(rl_run "$g" "$s")")
  done
  e="$mp3d/loc${g}_eval.json"
  [ -s "$e" ] || { $W locality eval --data "$D" --run "$mp3d/loc$g" --split val_unseen --labels nearest --json > "$e.tmp" && mv "$e.tmp" "$e"; }
  predictors+=(--locality "Matterport3D train, ${g}x$g=$e")
done
$W results collect --out "docs/results/$results.json" \
  --caption "The grid sweep with predicted maps: $win_label with the g x g Locality Predictor (cells 0.5 m, trained on Matterport3D) in its Matterport3D stage (9000 teacher-forced iterations, cosine lr, from the procedural best.pt of the second-procedural-stage chain) and its RL stage (3000 iterations, --rl-weight 1, lr 1e-4 cosine) with $seeds seeds; $base_label's RL seeds for reference; small profile, semantic features at noise 0, one core per run (scripts/win_grid_sweep.sh)" \
  "${rows[@]}"
$W results collect --out "docs/results/${results}_predictors.json" \
  --caption "The grid sweep's Locality Predictors on Matterport3D val_unseen: trained on Matterport3D train, semantic features, seed 0, one core, 0.5 m cells, nearest ground truth (scripts/win_grid_sweep.sh)" \
  "${predictors[@]}"
$W results readme
report_runs=("$chain/${b}_rl")
for g in "${grids[@]}"; do report_runs+=("$(rl_run "$g" 0)"); done
$W report --runs "docs/results/$results.json" "docs/results/${results}_predictors.json" "${report_runs[@]}" "$D" \
  --out "$runs/report" > /dev/null
