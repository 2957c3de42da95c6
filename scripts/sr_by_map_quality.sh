#!/usr/bin/env bash
# Where WIN's gain over its baseline is won and lost (issue 18: "agent SR by map quality"), for an
# agent pair's RL seeds (PAIR=vlnbert, default, or stp; scripts/rl_stage_seeds.sh): each seed's
# best.pt scored episode by episode on val_seen and val_unseen (the files
# scripts/seen_unseen_structure.sh writes, made here where missing), and the WIN agent's Locality
# Predictor (MP3D_RUNS/loc5) scored path by path on the same splits (`winnav locality eval
# --per-path`). scripts/sr_by_map_quality.py then cuts each split's paths into quartiles by the
# predictor's accuracy along the path, and by its accuracy on the hidden cells, and gives both
# agents' SR per quartile, seeds pooled. Writes docs/analysis/r2r_mp3d_sr_by_map_quality.json
# (PAIR=stp: ..._stp.json); the per-path files go to MP3D_RUNS/loc5/per_path_SPLIT.jsonl.
# Usage: scripts/sr_by_map_quality.sh [CHAIN (default ../runs/rl_restart, PAIR=stp:
# ../runs/rl_restart_stp)] [SEEDS_RUNS (default ../runs/rl_seeds)] [MP3D_RUNS (default
# ../runs/mp3d)] [MP3D_ROOT]; SEEDS (default 3); WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_sr_by_map_quality
chain="${1:-../runs/rl_restart${chain_pair:+_stp}}"
seeds_runs="${2:-../runs/rl_seeds}"
loc="${3:-../runs/mp3d}/loc5"
D="${4:-../shared/data/mp3d}"
seeds="${SEEDS:-3}"
require_seeds "$seeds"
[ -f "$loc/best.pt" ] || { echo "sr_by_map_quality.sh: $loc/best.pt: missing (the 5x5 predictor the WIN agents read)" >&2; exit 1; }
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
mkdir -p docs/analysis
out="docs/analysis/$results.json"
parts="$(mktemp -d)"
trap 'rm -rf "$parts"' EXIT
for split in val_seen val_unseen; do
  paths="$loc/per_path_$split.jsonl"
  [ -s "$paths" ] || $W locality eval --data "$D" --run "$loc" --split "$split" --per-path "$paths" > /dev/null
  runs=()
  for r in "$b" "$w"; do
    label="$(label_of "$r")"
    for ((s = 0; s < seeds; s++)); do
      run="$(seed_run "$r" "$s")"
      per_episode "$run" "$split" "$run/by_length/$split"
      runs+=(--run "$label=$run/by_length/$split.jsonl")
    done
  done
  for field in accuracy hidden_accuracy; do
    python3 scripts/sr_by_map_quality.py --paths "$paths" --field "$field" "${runs[@]}" --json > "$parts/${split}_$field.json"
    python3 scripts/sr_by_map_quality.py --paths "$paths" --field "$field" "${runs[@]}"
  done
done
python3 - "$out" "$parts" "$base_label and $win_label after the RL stage ($seeds seeds pooled) on Matterport3D R2R, SR per quartile of paths by the 5x5 Locality Predictor's accuracy along the path (all known cells, and hidden cells only: those the agent cannot see); sr_minus_first is $win_label minus $base_label (scripts/sr_by_map_quality.sh, scripts/sr_by_map_quality.py)" <<'PY'
import json, os, sys
out, parts, caption = sys.argv[1:]
doc = {"caption": caption}
for split in ("val_seen", "val_unseen"):
    for field in ("accuracy", "hidden_accuracy"):
        doc[f"{split}_{field}"] = json.load(open(f"{parts}/{split}_{field}.json"))
with open(out + ".tmp", "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
os.replace(out + ".tmp", out)
PY
echo "wrote $out"
