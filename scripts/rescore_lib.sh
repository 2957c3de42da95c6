# Sourced by the scripts that navigate a trained run's best.pt again under `agent run` overrides
# (scripts/win_map_quality.sh, win_fusion_eps.sh, win_map_ablation.sh), or score it episode by
# episode (scripts/mp3d_rl_long.sh, seen_unseen_structure.sh), after they set W (the winnav binary)
# and D (the dataset root): defines rescore() and per_episode().
# shellcheck shell=bash
: "${W:?set W before sourcing scripts/rescore_lib.sh}" "${D:?set D before sourcing scripts/rescore_lib.sh}"
rescore() {  # rescore RUN SPLIT PREDS EVAL [AGENT_RUN_ARGS...]: RUN's best.pt on SPLIT under the
  # overrides, its trajectories into PREDS and `winnav eval --json` into EVAL (all or nothing);
  # an EVAL already written is kept
  local run="$1" split="$2" preds="$3" eval="$4"; shift 4
  [ -s "$eval" ] && return
  $W agent run --run "$run" --data "$D" --split "$split" "$@" --out "$preds"
  $W eval --data "$D" --split "$split" --preds "$preds" --json > "$eval.tmp"
  mv "$eval.tmp" "$eval"
}
per_episode() {  # per_episode RUN SPLIT PREFIX: RUN's best.pt on SPLIT, its trajectories into
  # PREFIX.json and `winnav eval --per-episode` lines into PREFIX.jsonl (all or nothing); a
  # PREFIX.jsonl already written is kept
  local run="$1" split="$2" prefix="$3"
  [ -s "$prefix.jsonl" ] && return
  mkdir -p "$(dirname "$prefix")"
  $W agent run --run "$run" --data "$D" --split "$split" --out "$prefix.json"
  $W eval --data "$D" --split "$split" --preds "$prefix.json" --per-episode "$prefix.jsonl.tmp" > /dev/null
  mv "$prefix.jsonl.tmp" "$prefix.jsonl"
}
