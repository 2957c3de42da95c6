#!/usr/bin/env bash
# The Locality Predictor's quality by distance on Matterport3D val_unseen (issue 18: where WIN's
# gain is lost). Trains what is missing under MP3D_RUNS: the semantic features, a 5x5 predictor
# (2 epochs, as scripts/mp3d_runs_lib.sh) and a 9x9 one (3 epochs, as the demo), one core each.
# Then `winnav locality eval` scores each against both ground-truth rules (nearest, extent) and
# prints its table by ring: ring k holds the cells k cells (k x 0.5 m) from the agent's, with the
# share of them that the ground truth knows and the accuracy / hidden-cell accuracy / mIoU of the
# predictor and of the prior-only and visible-only references (the table `locality eval` prints,
# here from its --json). All of it goes into
# docs/analysis/locality_mp3d_by_ring.json. About 15 minutes from nothing, seconds once trained.
# Usage: scripts/locality_by_ring.sh [MP3D_RUNS (default ../runs/mp3d)]; MP3D_ROOT (default
# ../shared/data/mp3d); WINNAV names another winnav binary.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
D="${MP3D_ROOT:-../shared/data/mp3d}"
runs="${1:-../runs/mp3d}"
F="$runs/mp3d_sem.hdf5"
mkdir -p "$runs" docs/analysis
[ -s "$F" ] || $W features build --data "$D" --kind semantic --out "$F"
[ -f "$runs/loc5/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 5 --epochs 2 --threads 1 --out "$runs/loc5"
[ -f "$runs/loc9/best.pt" ] || $W locality train --data "$D" --features "$F" --grid 9 --epochs 3 --threads 1 --out "$runs/loc9"
evals=()
for g in 5 9; do
  for rule in nearest extent; do
    e="$runs/loc${g}_by_ring_$rule.json"
    $W locality eval --data "$D" --run "$runs/loc$g" --split val_unseen --labels "$rule" --json > "$e"
    evals+=("$e")
  done
done
python3 - "${evals[@]}" > docs/analysis/locality_mp3d_by_ring.json <<'PY'
import json, sys
rows = []
for path in sys.argv[1:]:
    e = json.load(open(path))
    run = json.load(open(e["run"] + "/config.json"))["train"]
    rows.append({"grid": run["grid"], "epochs": run["epochs"], "labels": e["labels"], "split": e["split"],
                 "steps": e["steps"], "predictor": e["predictor"], "prior_only": e["prior_only"],
                 "visible_only": e["visible_only"], "by_ring": e["by_ring"]})
    # The ring table of `locality eval`, from the same scores (to stderr: stdout is the file).
    print(f"{run['grid']}x{run['grid']} predictor, {e['labels']} ground truth: ring, known %, accuracy %, "
          "hidden accuracy %, mIoU; prior-only accuracy %", file=sys.stderr)
    for k in e["by_ring"]:
        p = k["predictor"]
        hidden = f"{100 * p['hidden_accuracy']:5.1f}" if p["hidden_cells"] else "    -"
        print(f"  {k['ring']}  {100 * k['known_share']:5.1f}  {100 * p['accuracy']:5.1f}  {hidden}  "
              f"{100 * p['miou']:5.1f}  {100 * k['prior_only']['accuracy']:5.1f}", file=sys.stderr)
print(json.dumps({"caption": "The Locality Predictor on Matterport3D val_unseen by ring (Chebyshev distance in 0.5 m "
                  "cells from the agent's cell), semantic features at noise 0, seed 0, one core "
                  "(scripts/locality_by_ring.sh)", "rows": rows}, indent=1))
PY
echo "wrote docs/analysis/locality_mp3d_by_ring.json"
