#!/usr/bin/env bash
# How much of an agent pair's RL result is the seed (issue 17: the best agent; issue 18: the WIN
# agent against its baseline): stage 3 of scripts/mp3d_rl_long.sh's second-procedural-stage
# chain (TAG=restart) again from the same Matterport3D best.pt, with seeds 1..SEEDS-1 (default
# SEEDS=3); seed 0 is the chain's own RL stage. PAIR=vlnbert (default: VLN-BERT and WIN +
# VLN-BERT) or PAIR=stp (TD-STP and WIN + STP, about twice as slow per iteration). The seed draws
# the episodes, the dropout masks and the sampled pass's actions; the recipe is the chain's: 3000
# iterations, --rl-weight 1, lr 1e-4 cosine, validated every 750, one core per run, two at a
# time. Then, with RANKS2=1 (default), each agent's stage once more at seed 0 as two
# data-parallel ranks of 8 (--nproc 2, both cores, one agent after the other): 16 instructions
# per iteration instead of 8, a less noisy sampled-pass gradient at the same lr and number of
# updates. Last, each agent's seeds averaged into one model (winnav average, a model soup),
# scored on both splits. Writes docs/results/r2r_mp3d_rl_seeds.json (PAIR=stp:
# r2r_mp3d_rl_seeds_stp.json; rows sharing a label are seeds: mean ± std), the curves and the
# README table, and docs/analysis/<that name>_soup.json.
# Usage: scripts/rl_stage_seeds.sh [CHAIN (default ../runs/rl_restart, PAIR=stp:
# ../runs/rl_restart_stp)] [OUT (default ../runs/rl_seeds)] [MP3D_RUNS (default ../runs/mp3d)]
# [MP3D_ROOT]; WINNAV names another winnav binary; MAX_MINUTES stops every run at a checkpoint
# and a rerun continues it.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_rl_seeds
chain="${1:-../runs/rl_restart${chain_pair:+_stp}}"
runs="${2:-../runs/rl_seeds}"
seeds="${SEEDS:-3}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh "$runs" "${3:-../runs/mp3d}" "${4:-../shared/data/mp3d}"
for r in "$b" "$w"; do
  for stage in mp3d rl; do
    [ -f "$chain/${r}_$stage/report.json" ] || { echo "rl_stage_seeds.sh: $chain/${r}_$stage/report.json: missing (run ${chain_pair}PROC_INIT_FROM=../runs/rl_long TAG=restart RL_ITERATIONS=3000 bash scripts/mp3d_rl_long.sh $chain first)" >&2; exit 1; }
  done
done
rl() {  # rl AGENT NAME RUN SEED [ARGS...]: the chain's RL stage of NAME's Matterport3D best.pt into RUNS/RUN
  local agent="$1" name="$2" run="$3" seed="$4"; shift 4
  train "$runs/$run" --data "$D" --features "$F" --task r2r --agent "$agent" "$@" \
    --init "$chain/${name}_mp3d/best.pt" --iterations 3000 --validate-every 750 \
    --lr 1e-4 --lr-schedule cosine --rl-weight 1 --threads 1 --seed "$seed" >> "$runs/$run.log" 2>&1
}
win_map=(--locality "$mp3d/loc5")
labels=("$base_label, Matterport3D best.pt + 3000 with RL" "$win_label (5x5 predicted map), Matterport3D best.pt + 3000 with RL")
rows=(--run "${labels[0]}=$chain/${b}_rl" --run "${labels[1]}=$chain/${w}_rl")
done_runs=()
for ((s = 1; s < seeds; s++)); do
  rl "$base" "$b" "${b}_rl_seed$s" "$s" &
  first=$!
  rl "$win" "$w" "${w}_rl_seed$s" "$s" "${win_map[@]}" &
  second=$!
  wait "$first"
  wait "$second"
  rows+=(--run "${labels[0]}=$runs/${b}_rl_seed$s" --run "${labels[1]}=$runs/${w}_rl_seed$s")
  done_runs+=("${b}_rl_seed$s" "${w}_rl_seed$s")
done
if [ "${RANKS2:-1}" = 1 ]; then
  rl "$base" "$b" "${b}_rl_2ranks" 0 --nproc 2
  rl "$win" "$w" "${w}_rl_2ranks" 0 --nproc 2 "${win_map[@]}"
  rows+=(--run "${labels[0]}, 2 ranks x 8 (16 per iteration)=$runs/${b}_rl_2ranks"
         --run "${labels[1]}, 2 ranks x 8 (16 per iteration)=$runs/${w}_rl_2ranks")
  done_runs+=("${b}_rl_2ranks" "${w}_rl_2ranks")
fi
finished "${done_runs[@]}"
start_sr() {  # start_sr NAME: val_unseen SR of NAME's Matterport3D best.pt, one decimal
  python3 -c 'import json, sys; print("%.1f" % json.load(open(sys.argv[1]))["val_unseen"]["sr"])' "$chain/${1}_mp3d/report.json"
}
$W results collect --out "docs/results/$results.json" \
  --caption "The RL stage of the second-procedural-stage chain with $seeds seeds: 3000 iterations of each agent's Matterport3D best.pt (val_unseen SR $(start_sr "$b") $base_label, $(start_sr "$w") $win_label), --rl-weight 1, lr 1e-4 cosine, batch 8 (or 2 ranks of 8 where the label says so), small profile, semantic features at noise 0, one core per rank; seed 0 is the chain's own stage (scripts/rl_stage_seeds.sh)" \
  "${rows[@]}"
for r in "${done_runs[@]}"; do
  $W results curves --run "$runs/$r" --out "docs/results/${results}_$r.png"
done
$W results readme
# A model soup: each agent's seeds averaged into one model (winnav average), scored on both
# splits into docs/analysis/<results>_soup.json.
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
for r in "$b" "$w"; do
  soup="$runs/${r}_rl_soup" members=(--run "$chain/${r}_rl")
  for ((s = 1; s < seeds; s++)); do members+=(--run "$runs/${r}_rl_seed$s"); done
  [ -f "$soup/best.pt" ] || $W average "${members[@]}" --out "$soup"
  for split in val_seen val_unseen; do rescore "$soup" "$split" "$soup/$split.preds.json" "$soup/eval_$split.json"; done
done
mkdir -p docs/analysis
python3 - "$runs" "$b" "$w" > "docs/analysis/${results}_soup.json" <<'PY'
import json, sys
runs = sys.argv[1]
out = {"caption": "Each agent's RL seeds averaged element-wise into one model (winnav average), best.pt of each "
                  "seed; Matterport3D R2R (scripts/rl_stage_seeds.sh)"}
for r in sys.argv[2:]:
    soup = "%s/%s_rl_soup" % (runs, r)
    out[r] = {"averaged_from": json.load(open(soup + "/average.json"))["averaged_from"]}
    for split in ("val_seen", "val_unseen"):
        out[r][split] = json.load(open("%s/eval_%s.json" % (soup, split)))
print(json.dumps(out, indent=1))
PY
