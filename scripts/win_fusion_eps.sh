#!/usr/bin/env bash
# The ε of WIN's action fusion, tuned on val_seen only (issue 18): trained WIN runs navigate
# Matterport3D R2R val_seen and val_unseen again with `agent run --room-prior-eps E` for each E
# (probabilities × (ε + q(a)); larger ε, weaker map; 100 all but switches the fusion off), no
# retraining. Each score goes to OUT/eval_NAME_eps<E>_<split>.json (winnav eval --json); the
# table printed at the end marks, per run, the ε with the best val_seen SR, and RESULTS (a
# results file, e.g. docs/results/r2r_mp3d_win_eps.json, captioned CAPTION) gets a row per run
# and ε. One core, about a minute per ε and split here. Reruns skip the scores already written.
# Usage: scripts/win_fusion_eps.sh OUT RESULTS NAME=RUN ... ; EPS (default "0.03 0.1 0.3 1 3 100"),
# MP3D_ROOT (default ../shared/data/mp3d); WINNAV names another binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
D="${MP3D_ROOT:-../shared/data/mp3d}"
usage="usage: scripts/win_fusion_eps.sh OUT RESULTS NAME=RUN ..."
out="${1:?$usage}"
results="${2:?$usage}"
shift 2
[ "$#" -gt 0 ] || { echo "$usage" >&2; exit 2; }
read -r -a eps <<< "${EPS:-0.03 0.1 0.3 1 3 100}"
mkdir -p "$out"
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
rescored=()
for spec in "$@"; do
  name="${spec%%=*}" run="${spec#*=}"
  [ -f "$run/config.json" ] || { echo "win_fusion_eps.sh: $run/config.json: missing (not a winnav train run)" >&2; exit 1; }
  for e in "${eps[@]}"; do
    for split in val_seen val_unseen; do
      rescore "$run" "$split" "$out/preds_${name}_eps${e}_$split.json" "$out/eval_${name}_eps${e}_$split.json" \
        --room-prior-eps "$e"
    done
    rescored+=(--rescored "$name, ε $e=$run:$out/eval_${name}_eps${e}_val_seen.json:$out/eval_${name}_eps${e}_val_unseen.json")
  done
done
python3 - "$out" "${eps[*]}" "$@" <<'PY'
import json, sys
out, eps, specs = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
print("%-14s %6s %14s %16s" % ("run", "eps", "val_seen SR", "val_unseen SR"))
for spec in specs:
    name = spec.split("=", 1)[0]
    scores = {e: [json.load(open("%s/eval_%s_eps%s_%s.json" % (out, name, e, s)))["sr"] for s in ("val_seen", "val_unseen")]
              for e in eps}
    chosen = max(eps, key=lambda e: scores[e][0])
    for e in eps:
        mark = "  <- best on val_seen" if e == chosen else ""
        print("%-14s %6s %14.1f %16.1f%s" % (name, e, scores[e][0], scores[e][1], mark))
PY
$W results collect --out "$results" \
  --caption "${CAPTION:-WIN runs navigated again with another epsilon of the action fusion, probabilities x (epsilon + q(a)), no retraining (scripts/win_fusion_eps.sh)}" \
  "${rescored[@]}"
