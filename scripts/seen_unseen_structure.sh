#!/usr/bin/env bash
# Why val_seen scores below val_unseen here (issue 17 asks for val_seen above val_unseen), for an
# agent pair's RL seeds (PAIR=vlnbert, default, or stp; scripts/rl_stage_seeds.sh): each seed's
# best.pt scored episode by episode on val_seen and val_unseen, and seed 0's on the train
# instructions themselves (greedy, as at validation). Then scripts/sr_by_length.py, seeds pooled,
# reweights val_seen to val_unseen's mix of path lengths, of branching (navigable neighbours
# along the reference path) and of both. Writes docs/analysis/r2r_mp3d_seen_unseen_structure.json
# (PAIR=stp: ..._stp.json): per agent the three SRs, the reweighted val_seen SRs and the buckets,
# and per split the paths' mean length, branching and house size.
# Usage: scripts/seen_unseen_structure.sh [CHAIN (default ../runs/rl_restart, PAIR=stp:
# ../runs/rl_restart_stp)] [SEEDS_RUNS (default ../runs/rl_seeds)] [MP3D_ROOT]; SEEDS (default
# 3); WINNAV names another winnav binary. Per-episode files go to RUN/by_length/SPLIT.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
W="${WINNAV:-./build/release/winnav}"
# shellcheck source=scripts/pair_lib.sh
source scripts/pair_lib.sh
pair r2r_mp3d_seen_unseen_structure
chain="${1:-../runs/rl_restart${chain_pair:+_stp}}"
seeds_runs="${2:-../runs/rl_seeds}"
D="${3:-../shared/data/mp3d}"
seeds="${SEEDS:-3}"
# shellcheck source=scripts/rescore_lib.sh
source scripts/rescore_lib.sh
require_seeds "$seeds"
args=()  # per agent: NAME LABEL TRAIN.jsonl, then its seeds' val_seen and val_unseen files
for r in "$b" "$w"; do
  label="$(label_of "$r")"
  per_episode "$(seed_run "$r" 0)" train "$(seed_run "$r" 0)/by_length/train"
  args+=("$r" "$label" "$(seed_run "$r" 0)/by_length/train.jsonl" "$seeds")
  for ((s = 0; s < seeds; s++)); do
    run="$(seed_run "$r" "$s")"
    for split in val_seen val_unseen; do per_episode "$run" "$split" "$run/by_length/$split"; done
    args+=("$run/by_length/val_seen.jsonl" "$run/by_length/val_unseen.jsonl")
  done
done
mkdir -p docs/analysis
python3 - "$D" "${args[@]}" > "docs/analysis/$results.json.tmp" <<'PY'
import json, statistics, subprocess, sys

sys.path.insert(0, "scripts")
import sr_by_length  # noqa: E402  (its neighbour counts: one definition of branching)

root, rest = sys.argv[1], sys.argv[2:]
out = {"caption": "val_seen against val_unseen on Matterport3D R2R for each agent's RL seeds (pooled): val_seen's SR "
                  "reweighted to val_unseen's mix of path lengths, of branching (mean navigable neighbours of the "
                  "reference path's viewpoints before the goal) and of both; train is seed 0's best.pt on the train "
                  "instructions, greedy (scripts/seen_unseen_structure.sh, scripts/sr_by_length.py)",
       "agents": {}, "splits": {}}


def sr_of(lines_file):
    values = [json.loads(line)["sr"] for line in open(lines_file)]
    return sum(values) / len(values)


while rest:
    name, label, train, seeds = rest[:4]
    files = rest[4:4 + 2 * int(seeds)]
    rest = rest[4 + 2 * int(seeds):]
    seen, unseen = files[0::2], files[1::2]
    agent = {"label": label, "seeds": int(seeds), "sr_train_seed0": sr_of(train),
             "sr_val_seen_per_seed": [sr_of(f) for f in seen], "sr_val_unseen_per_seed": [sr_of(f) for f in unseen]}
    for by in ("length", "branching", "both"):
        cmd = [sys.executable, "scripts/sr_by_length.py", "--data", root, "--by", by, "--json"]
        for f in seen:
            cmd += ["--seen", f]
        for f in unseen:
            cmd += ["--unseen", f]
        agent["by_" + by] = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    out["agents"][name] = agent

for split in ("train", "val_seen", "val_unseen"):
    paths = json.load(open(f"{root}/R2R/R2R_{split}.json"))
    graphs, branching, sizes = {}, [], []
    for p in paths:
        g = sr_by_length.neighbours(root, p["scan"], graphs)
        branching.append(statistics.mean(g[v] for v in p["path"][:-1]))
        sizes.append(len(g))
    out["splits"][split] = {"paths": len(paths), "scans": len(graphs),
                            "mean_distance_m": statistics.mean(p["distance"] for p in paths),
                            "mean_branching": statistics.mean(branching),
                            "share_branching_at_least_4.5": 100.0 * sum(b >= 4.5 for b in branching) / len(branching),
                            "mean_house_viewpoints": statistics.mean(sizes)}
print(json.dumps(out, indent=1))
PY
mv "docs/analysis/$results.json.tmp" "docs/analysis/$results.json"
python3 - "docs/analysis/$results.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for name, a in d["agents"].items():
    print(f"{a['label']}: train {a['sr_train_seed0']:.1f} (seed 0), val_seen {a['by_length']['sr_val_seen']:.1f}, "
          f"val_unseen {a['by_length']['sr_val_unseen']:.1f}; val_seen at val_unseen's lengths "
          f"{a['by_length']['sr_val_seen_at_val_unseen_lengths']:.1f}, branching {a['by_branching']['sr_val_seen_at_val_unseen_mix']:.1f}, "
          f"both {a['by_both']['sr_val_seen_at_val_unseen_mix']:.1f}")
for split, s in d["splits"].items():
    print(f"{split}: {s['paths']} paths in {s['scans']} houses, {s['mean_distance_m']:.2f} m, "
          f"{s['mean_branching']:.2f} neighbours ({s['share_branching_at_least_4.5']:.1f} % at 4.5 or more), "
          f"{s['mean_house_viewpoints']:.0f} viewpoints in the house of the average path")
PY
