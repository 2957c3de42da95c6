#!/usr/bin/env bash
# scripts/sr_by_length.py on a hand-made root: buckets by the R2R file's distance, SR per bucket,
# val_seen reweighted to val_unseen's mix of lengths; buckets by the reference path's branching
# (navigable neighbours from the connectivity graph, excluded nodes not counted) and by both;
# per-seed files pooled; and one-line errors naming the file and the line for a foreign
# instruction, a line that is not `winnav eval --per-episode` output, a missing graph and a
# path viewpoint the graph lacks.
# Usage: test_sr_by_length.sh SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
SCRIPT="$1/scripts/sr_by_length.py"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/R2R" "$T/connectivity"
# Scan s: hub H is unobstructed to L1..L5 and to the excluded X (5 neighbours, not 6), each Li to H only (1).
python3 - "$T/connectivity/s_connectivity.json" <<'PY'
import json, sys
ids = ["H", "L1", "L2", "L3", "L4", "L5", "X"]
hub = [i != 0 for i in range(7)]
nodes = [{"image_id": v, "included": v != "X", "unobstructed": hub if v == "H" else [i == 0 for i in range(7)]} for v in ids]
json.dump(nodes, open(sys.argv[1], "w"))
PY
# Branching of each path (mean over its viewpoints before the goal): [H,L1] 5, [L1,H,L2] 3, [L1,H] 1.
echo '[{"path_id": 1, "distance": 7.0, "scan": "s", "path": ["H", "L1"]},
       {"path_id": 2, "distance": 11.0, "scan": "s", "path": ["L1", "H", "L2"]},
       {"path_id": 3, "distance": 13.0, "scan": "s", "path": ["L1", "H"]}]' > "$T/R2R/R2R_val_seen.json"
echo '[{"path_id": 10, "distance": 7.5, "scan": "s", "path": ["L1", "H"]},
       {"path_id": 11, "distance": 9.0, "scan": "s", "path": ["H", "L1"]},
       {"path_id": 12, "distance": 12.5, "scan": "s", "path": ["L1", "H", "L2"]}]' > "$T/R2R/R2R_val_unseen.json"
line() { echo "{\"instr_id\": \"$1\", \"sr\": $2, \"spl\": $3}"; }
{ line 1_0 100 90; line 2_0 0 0; line 3_0 0 0; line 3_1 100 80; } > "$T/seen.jsonl"
{ line 10_0 100 100; line 10_1 0 0; line 11_0 0 0; line 12_0 100 50; } > "$T/unseen.jsonl"
python3 "$SCRIPT" --data "$T" --seen "$T/seen.jsonl" --unseen "$T/unseen.jsonl" --json > "$T/out.json"
python3 - "$T/out.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
seen, unseen = r["val_seen"], r["val_unseen"]
assert [b["episodes"] for b in seen] == [1, 0, 1, 2], seen
assert [b["episodes"] for b in unseen] == [2, 1, 0, 1], unseen
assert seen[3]["sr"] == 50 and seen[3]["spl"] == 40 and seen[1]["sr"] is None, seen
assert unseen[0]["share"] == 50 and unseen[0]["sr"] == 50, unseen
assert r["sr_val_seen"] == 50 and r["sr_val_unseen"] == 50, r
# 0.5 · 100 (< 8 m) + 0.25 · 0 (8-10 m: val_seen has none, val_unseen's own 0) + 0.25 · 50 (>= 12 m)
assert abs(r["sr_val_seen_at_val_unseen_lengths"] - 62.5) < 1e-9, r
PY
python3 "$SCRIPT" --data "$T" --seen "$T/seen.jsonl" --unseen "$T/unseen.jsonl" | grep -q "val_seen at val_unseen's path lengths 62.5"
# By branching: buckets < 3.5, 3.5-4.5, 4.5-5.5, >= 5.5; val_seen's seed files pooled.
head -n 2 "$T/seen.jsonl" > "$T/seen_a.jsonl"
tail -n 2 "$T/seen.jsonl" > "$T/seen_b.jsonl"
python3 "$SCRIPT" --data "$T" --by branching --seen "$T/seen_a.jsonl" --seen "$T/seen_b.jsonl" --unseen "$T/unseen.jsonl" --json > "$T/branching.json"
python3 "$SCRIPT" --data "$T" --by both --seen "$T/seen.jsonl" --unseen "$T/unseen.jsonl" --json > "$T/both.json"
python3 - "$T/branching.json" "$T/both.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["by"] == "branching" and len(r["buckets"]) == 4, r
seen, unseen = r["val_seen"], r["val_unseen"]
assert [b["episodes"] for b in seen] == [3, 0, 1, 0], seen
assert abs(seen[0]["sr"] - 100 / 3) < 1e-9 and seen[2]["sr"] == 100, seen
assert [b["episodes"] for b in unseen] == [3, 0, 1, 0] and unseen[2]["sr"] == 0, unseen
# 0.75 · 33.3 (< 3.5) + 0.25 · 100 (4.5-5.5)
assert abs(r["sr_val_seen_at_val_unseen_mix"] - 50) < 1e-9 and r["val_seen_buckets_missing"] == 0, r
b = json.load(open(sys.argv[2]))
assert len(b["buckets"]) == 16 and b["buckets"][2] == "< 8 m, 4.5-5.5 neighbours", b["buckets"]
assert [i for i, x in enumerate(b["val_seen"]) if x["episodes"]] == [2, 8, 12], b["val_seen"]
assert [i for i, x in enumerate(b["val_unseen"]) if x["episodes"]] == [0, 6, 12], b["val_unseen"]
# In common only >= 12 m, < 3.5 (val_seen's 50 there); the other two keep val_unseen's own SR:
# 0.5 · 50 (< 8 m, < 3.5) + 0.25 · 0 (8-10 m, 4.5-5.5) + 0.25 · 50
assert b["val_seen_buckets_missing"] == 2 and abs(b["sr_val_seen_at_val_unseen_mix"] - 37.5) < 1e-9, b
PY
# An instruction of another split, and a line that is not an episode line: exit 1, file and line named.
fails() {  # fails SEEN UNSEEN MESSAGE: the script exits 1 and prints MESSAGE
  if python3 "$SCRIPT" --data "$T" --seen "$1" --unseen "$2" 2> "$T/err.txt"; then
    echo "FAIL: $1, $2 were accepted"; exit 1
  fi
  grep -qF "$3" "$T/err.txt" || { echo "FAIL: expected '$3', got: $(cat "$T/err.txt")"; exit 1; }
}
{ cat "$T/seen.jsonl"; line 99_0 100 100; } > "$T/foreign.jsonl"
fails "$T/foreign.jsonl" "$T/unseen.jsonl" "foreign.jsonl: line 5: instr_id '99_0' is not in R2R_val_seen.json"
{ cat "$T/unseen.jsonl"; echo '{"instr_id": "10_2"}'; } > "$T/nosr.jsonl"
fails "$T/seen.jsonl" "$T/nosr.jsonl" "nosr.jsonl: line 5: not an episode line"
fails "$T/seen.jsonl" "$T/missing.jsonl" "missing.jsonl"
# A path viewpoint the graph lacks (X is excluded), and a scan without a graph.
cp -r "$T" "$T.bad"
trap 'rm -rf "$T" "$T.bad"' EXIT
sed -i 's/\["L1", "H", "L2"\]/["L1", "X", "L2"]/' "$T.bad/R2R/R2R_val_seen.json"
if python3 "$SCRIPT" --data "$T.bad" --by branching --seen "$T/seen.jsonl" --unseen "$T/unseen.jsonl" 2> "$T/err.txt"; then
  echo "FAIL: a path through an excluded viewpoint was accepted"; exit 1
fi
grep -qF "R2R_val_seen.json: entry 1: viewpoint 'X' is not an included node of scan 's'" "$T/err.txt" || { cat "$T/err.txt"; exit 1; }
rm "$T.bad/connectivity/s_connectivity.json"
if python3 "$SCRIPT" --data "$T.bad" --by both --seen "$T/seen.jsonl" --unseen "$T/unseen.jsonl" 2> "$T/err.txt"; then
  echo "FAIL: a missing graph was accepted"; exit 1
fi
grep -qF "s_connectivity.json: not a Matterport3D connectivity graph" "$T/err.txt" || { cat "$T/err.txt"; exit 1; }
echo "ok"
