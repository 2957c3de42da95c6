#!/usr/bin/env bash
# scripts/r2r_room_words.py on a hand-made root: the last room word of each instruction (longest
# phrase first: "living room" is not "room"), against the goal viewpoint's region label; one-line
# errors naming the file for a damaged episode entry or labels file. Usage: test_r2r_room_words.sh SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
SCRIPT="$1/scripts/r2r_room_words.py"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/R2R" "$T/regions"
echo '{"pano_info": {"s1": {"g1": {"label": "k"}, "g2": {"label": "h"}}}}' > "$T/regions/vp2room_label.json"
cat > "$T/R2R/R2R_val_unseen.json" <<'JSON'
[{"scan": "s1", "path": ["a", "g1"], "instructions": ["Leave the bedroom and stop in the kitchen.",
  "Walk past the kitchen into the living room.", "Go up the stairs and wait."]},
 {"scan": "s1", "path": ["b", "g2"], "instructions": ["Turn left and stop by the plant.", "Stop at the top of the stairs."]}]
JSON
python3 "$SCRIPT" --data "$T" --json > "$T/out.json"
python3 - "$T/out.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["instructions"] == 5, r
assert r["with_room_word"] == 80.0, r          # 4 of 5 name a room
assert r["last_names_goal_type"] == 25.0, r    # only "...stop in the kitchen." (k) at g1 (k)
assert r["mismatches"] == {"s->h": 1, "l->k": 1, "s->k": 1}, r
PY
python3 "$SCRIPT" --data "$T" > "$T/out.txt"
grep -q "80.0 % with a room word; the last one names the goal's room type in 25.0 % of those" "$T/out.txt"
echo '[{"scan": "s1", "path": [], "instructions": ["x"]}]' > "$T/R2R/R2R_val_seen.json"
if python3 "$SCRIPT" --data "$T" --split val_seen 2> "$T/err.txt"; then echo "FAIL: an empty path was accepted"; exit 1; fi
grep -qF "R2R_val_seen.json: entry 0 lacks 'scan', a non-empty 'path' or 'instructions'" "$T/err.txt"
echo '[1, 2' > "$T/regions/vp2room_label.json"
if python3 "$SCRIPT" --data "$T" 2> "$T/err.txt"; then echo "FAIL: a damaged labels file was accepted"; exit 1; fi
grep -qF "vp2room_label.json:" "$T/err.txt"
echo "ok"
