#!/usr/bin/env bash
# REVERIE on Matterport3D (issue 19): TD-STP and WIN + STP (the 5x5 Matterport3D predictor of
# scripts/mp3d_procedural_init.sh) with object tokens and the grounding head, small profile,
# semantic features at noise 0, a cosine lr, from scratch, the two agents of a seed side by side
# on one core each: ITERATIONS (default 1500; about 15 min a pair here, 3000 about 30), SEEDS
# (default "0 1 2") and VARIANT from the environment: "tf" (default) teacher forcing from
# scratch, runs in RUNS/<iterations>/<agent>/seed<s>; "r2r" the same from an R2R model of the
# same agent (teacher forcing on R2R train, R2R_ITERATIONS, default 2000, seed 0, one
# validation at its end; its last.pt, not a val-selected one, starts every seed), runs in
# RUNS/r2r/<agent> and RUNS/<iterations>-r2r/<agent>/seed<s>; "r2rproc" the same from the
# best.pt of the R2R runs of scripts/mp3d_procedural_init_stp.sh (R2R_RUNS, default
# ../runs/mp3d_stp), runs in RUNS/<iterations>-r2rproc. RL_ITERATIONS=N (default 0:
# none) then continues each seed's best.pt for N iterations at lr 1e-4 (cosine) twice: with
# TD-STP's sampled A2C pass and history teacher (--rl-weight 1), in RUNS/<folder>+rl<N>, and
# without it, the control, in RUNS/<folder>+tf<N> (not with RL_CONTROL=0). IL_RL=1 trains the
# main runs with that sampled pass from the first iteration (IL + RL, about 2.5 times the
# time), in RUNS/<folder>-rl. FEATURE_DROPOUT=P sets the dropout on the view features (the
# trainer's default is 0.3) of the main runs and their continuations, in RUNS/<folder>-fd<P>.
# AUG=N mixes N augmented REVERIE items (`winnav augment --task reverie --paths N`, seed 0, one
# instruction each, written once to RUNS/aug_reverie_N.json) into the main runs, half of each
# batch (AUG_RATIO, default 0.5), in RUNS/<folder>-aug<N> (RUNS/<folder>-aug<N>-ratio<R> for
# another AUG_RATIO R). AUG_PRETRAIN=P with AUG=N instead trains each seed P iterations on the
# augmented items alone (from the same start; in RUNS/<folder>-aug<N>-pre<P>+pre) and then the
# main run on REVERIE train alone from its last.pt, in RUNS/<folder>-aug<N>-pre<P>.
# Every finished run of the main folder is also run again with `agent run --stop-needs-mention`
# (no stop where no object seen has a name the instruction mentions) and scored on val_seen and
# val_unseen (RUN/stop_gate_<split>.json, kept; the run's progress in RUN/stop_gate_<split>.log):
# the rows "..., stop only where a mentioned object is seen" (not with STOP_GATE=0). Every run
# resumes where a kill stopped it. Then adds every finished run under RUNS to
# docs/results/reverie_mp3d.json (rows of labels not collected again are kept), draws the
# curves and regenerates the README table.
# Usage: [ITERATIONS=N] [SEEDS="0 1 2"] scripts/reverie_mp3d.sh [RUNS (default
# ../runs/reverie_mp3d)] [MP3D_RUNS (default ../runs/mp3d: mp3d_sem.hdf5 and loc5)] [MP3D_ROOT]
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-../runs/reverie_mp3d}"
# shellcheck source=scripts/mp3d_runs_lib.sh
source scripts/mp3d_runs_lib.sh
iterations="${ITERATIONS:-1500}"
variant="${VARIANT:-tf}"
recipe="--data $D --features $F --task reverie --validate-every 500 --lr-schedule cosine --threads 1"
case "$variant" in
  tf) folder="$iterations" ;;
  r2r) folder="$iterations-r2r" ;;
  r2rproc) folder="$iterations-r2rproc" ;;
  *) echo "reverie_mp3d.sh: VARIANT '$variant' is not tf, r2r or r2rproc" >&2; exit 2 ;;
esac
main=(--iterations "$iterations")
if [ "${IL_RL:-0}" = 1 ]; then folder="$folder-rl"; main+=(--rl-weight 1); fi
cont=(--lr 1e-4)  # the continuations: a lower lr, the main runs' feature dropout
if [ -n "${FEATURE_DROPOUT:-}" ]; then
  folder="$folder-fd$FEATURE_DROPOUT"
  main+=(--feature-dropout "$FEATURE_DROPOUT")
  cont+=(--feature-dropout "$FEATURE_DROPOUT")
fi
if [ -n "${AUG:-}" ]; then
  aug="$runs/aug_reverie_$AUG.json"
  [ -s "$aug" ] || $W augment --data "$D" --task reverie --paths "$AUG" --seed 0 --out "$aug"
  ratio="${AUG_RATIO:-0.5}"
  folder="$folder-aug$AUG"
  if [ -n "${AUG_PRETRAIN:-}" ]; then
    folder="$folder-pre$AUG_PRETRAIN"
  else
    if [ "$ratio" != 0.5 ]; then folder="$folder-ratio$ratio"; fi
    main+=(--aug "$aug" --aug-ratio "$ratio")
  fi
fi
pair() {  # pair DIR SEED INIT ARGS...: TD-STP and WIN + STP side by side, one core each, in
  # DIR/<agent>/seed<SEED>; INIT (empty: none) names the start model with {agent} for the agent
  local dir="$1" s="$2" init="$3"; shift 3
  mkdir -p "$dir"
  local agent
  for agent in tdstp win-stp; do
    local a=(--agent "$agent" --seed "$s")
    if [ "$agent" = win-stp ]; then a+=(--locality "$mp3d/loc5"); fi
    if [ -n "$init" ]; then a+=(--init "${init//\{agent\}/$agent}"); fi
    # shellcheck disable=SC2086
    train "$dir/$agent/seed$s" $recipe "${a[@]}" "$@" > "$dir/${agent}_seed$s.log" 2>&1 &
  done
  wait
}
seeds="${SEEDS:-0 1 2}"
init=""
if [ "$variant" = r2r ]; then
  pre="$runs/r2r"
  n2="${R2R_ITERATIONS:-2000}"
  r2r=(--data "$D" --features "$F" --task r2r --iterations "$n2" --validate-every "$n2" --lr-schedule cosine
    --threads 1 --seed 0)
  mkdir -p "$pre"
  train "$pre/tdstp" "${r2r[@]}" --agent tdstp > "$pre/tdstp.log" 2>&1 &
  train "$pre/win-stp" "${r2r[@]}" --agent win-stp --locality "$mp3d/loc5" > "$pre/win-stp.log" 2>&1 &
  wait
  init="$pre/{agent}/last.pt"
elif [ "$variant" = r2rproc ]; then
  start="${R2R_RUNS:-../runs/mp3d_stp}"
  for a in tdstp win-stp; do
    [ -f "$start/$a/best.pt" ] || { echo "reverie_mp3d.sh: no $start/$a/best.pt (run scripts/mp3d_procedural_init_stp.sh first)" >&2; exit 1; }
  done
  init="$start/{agent}/best.pt"
fi
for s in $seeds; do
  start="$init"
  if [ -n "${AUG_PRETRAIN:-}" ]; then
    pair "$runs/$folder+pre" "$s" "$init" --iterations "$AUG_PRETRAIN" --aug "$aug" --aug-ratio 1
    start="$runs/$folder+pre/{agent}/seed$s/last.pt"
  fi
  pair "$runs/$folder" "$s" "$start" "${main[@]}"
done
more="${RL_ITERATIONS:-0}"
if [ "$more" -gt 0 ]; then
  for s in $seeds; do
    pair "$runs/$folder+rl$more" "$s" "$runs/$folder/{agent}/seed$s/best.pt" --iterations "$more" "${cont[@]}" --rl-weight 1
    if [ "${RL_CONTROL:-1}" = 1 ]; then
      pair "$runs/$folder+tf$more" "$s" "$runs/$folder/{agent}/seed$s/best.pt" --iterations "$more" "${cont[@]}"
    fi
  done
fi
gate() {  # gate AGENT: the main folder's finished runs of AGENT, decoded with the stop gate
  local run split
  for run in "$runs/$folder/$1"/seed*; do
    [ -f "$run/report.json" ] || continue
    for split in val_seen val_unseen; do
      [ -s "$run/stop_gate_$split.json" ] && continue
      $W agent run --run "$run" --data "$D" --task reverie --split "$split" --stop-needs-mention \
        --out "$run/stop_gate_$split.preds.json" 2> "$run/stop_gate_$split.log"
      $W eval --data "$D" --task reverie --split "$split" --preds "$run/stop_gate_$split.preds.json" --json \
        > "$run/stop_gate_$split.tmp" && mv "$run/stop_gate_$split.tmp" "$run/stop_gate_$split.json"
    done
  done
}
if [ "${STOP_GATE:-1}" = 1 ]; then
  gate tdstp & td=$!  # one core each; a failed agent run stops the script (its log says why)
  gate win-stp & win=$!
  wait "$td"
  wait "$win"
fi
args=()
# Folders in byte order without the trailing slash, so that a run comes before its continuations.
for n in $(cd "$runs" && for d in */; do echo "${d%/}"; done | LC_ALL=C sort); do
  r="$runs/$n/"
  base="${n%%+*}"
  [ "$base" = r2r ] && continue
  [[ "$n" == *+pre ]] && continue  # the AUG_PRETRAIN stage: its runs start the main ones
  how="${base%%-*} iterations"  # then the folder's -r2r, -rl, -fd<P> and -aug<N> suffixes
  if [[ "$base" == *-r2rproc* ]]; then how="from R2R after a procedural start, $how"
  elif [[ "$base" == *-r2r* ]]; then how="from R2R, $how"; fi
  if [[ "$base" == *-rl* ]]; then how="$how of IL + RL"; fi
  if [[ "$base" == *-fd* ]]; then fd="${base##*-fd}"; how="$how, feature dropout ${fd%%-*}"; fi
  if [[ "$base" == *-aug* ]]; then
    rest="${base##*-aug}"
    if [[ "$rest" == *-pre* ]]; then how="$how after ${rest##*-pre} iterations on ${rest%%-*} augmented items alone"
    else how="$how with ${rest%%-*} augmented items"; fi
    if [[ "$rest" == *-ratio* ]]; then how="$how at ratio ${rest##*-ratio}"; fi
  fi
  case "$n" in
    *+rl*) how="$how + ${n##*+rl} with RL" ;;
    *+tf*) how="$how + ${n##*+tf} without RL" ;;
  esac
  for agent in tdstp win-stp; do
    name="TD-STP"
    if [ "$agent" = win-stp ]; then name="WIN + STP (5x5 predicted map)"; fi
    for run in "$r$agent"/seed*; do
      [ -f "$run/report.json" ] || continue
      args+=(--run "$name, $how=$run")
      if [ -s "$run/stop_gate_val_seen.json" ] && [ -s "$run/stop_gate_val_unseen.json" ]; then
        args+=(--rescored "$name, $how, stop only where a mentioned object is seen=$run:$run/stop_gate_val_seen.json:$run/stop_gate_val_unseen.json")
      fi
    done
  done
done
$W results collect --keep --out docs/results/reverie_mp3d.json \
  --caption "REVERIE on Matterport3D: small profile, semantic features at noise 0, teacher forcing (IL + RL where the label says so) with a cosine lr, feature dropout 0.3 unless the label says otherwise, 8 instructions per iteration (half of them, or the label's ratio, augmented items of winnav augment --task reverie where the label says so, or none after a stage on them alone), from scratch or (from R2R) from 2000 R2R iterations of the same agent or (after a procedural start) from the best.pt of scripts/mp3d_procedural_init_stp.sh, best.pt by val_unseen SPL, one core per run (scripts/reverie_mp3d.sh); RGS and RGSPL from the grounding head; RGS, biggest box: the same trajectories with the stop viewpoint's largest box; stop only where a mentioned object is seen: the same best.pt run again with agent run --stop-needs-mention (no RGS, biggest box)" \
  "${args[@]}"
$W results curves --run "$runs/$folder/tdstp/seed0" --out "docs/results/reverie_mp3d_tdstp_$folder.png"
$W results curves --run "$runs/$folder/win-stp/seed0" --out "docs/results/reverie_mp3d_winstp_$folder.png"
$W results readme
