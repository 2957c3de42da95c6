#!/usr/bin/env bash
# scripts/sr_by_length.py on a hand-made root: buckets by the R2R file's distance, SR per bucket,
# val_seen reweighted to val_unseen's mix of lengths, and one-line errors naming the file and the
# line for a foreign instruction or a line that is not `winnav eval --per-episode` output.
# Usage: test_sr_by_length.sh SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
SCRIPT="$1/scripts/sr_by_length.py"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/R2R"
echo '[{"path_id": 1, "distance": 7.0}, {"path_id": 2, "distance": 11.0}, {"path_id": 3, "distance": 13.0}]' > "$T/R2R/R2R_val_seen.json"
echo '[{"path_id": 10, "distance": 7.5}, {"path_id": 11, "distance": 9.0}, {"path_id": 12, "distance": 12.5}]' > "$T/R2R/R2R_val_unseen.json"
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
echo "ok"
