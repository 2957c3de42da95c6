#!/usr/bin/env bash
# scripts/sr_by_map_quality.py on hand-made files: paths sorted by the predictor's accuracy and cut
# into equal groups, SR and SPL per agent and group, each agent's SR minus the first's, a label
# given twice pooled (seeds), a path of two ids, a path without a known cell counted apart, the
# hidden-accuracy field; and one-line errors naming the file and line for an episode whose path
# is not in the paths file, a paths line out of range and more groups than paths.
# Usage: test_sr_by_map_quality.sh SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
SCRIPT="$1/scripts/sr_by_map_quality.py"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
path() { echo "{\"ids\": $1, \"scan\": \"s\", \"steps\": 4, \"cells\": 100, \"accuracy\": $2, \"hidden_cells\": $4, \"hidden_accuracy\": $3}"; }
{ path '["1"]' 0.9 0.2 10; path '["2", "7"]' 0.3 0.8 20; path '["3"]' 0.6 0.4 30; path '["4"]' 0.1 0.6 40; path '["5"]' null null 0; } > "$T/paths.jsonl"
line() { echo "{\"instr_id\": \"$1\", \"sr\": $2, \"spl\": $3}"; }
# By accuracy: group 0 = paths 4 and 2 (ids 2 and 7), group 1 = paths 3 and 1; path 5 unscored.
{ line 4_0 0 0; line 2_0 100 80; line 7_1 0 0; line 3_0 100 100; line 1_0 0 0; line 5_0 100 50; } > "$T/base.jsonl"
{ line 4_0 100 90; line 2_0 100 70; } > "$T/win_a.jsonl"
{ line 7_1 100 100; line 3_0 0 0; line 1_0 0 0; line 5_0 0 0; } > "$T/win_b.jsonl"
python3 "$SCRIPT" --paths "$T/paths.jsonl" --buckets 2 --run "base=$T/base.jsonl" \
  --run "win=$T/win_a.jsonl" --run "win=$T/win_b.jsonl" --json > "$T/out.json"
python3 - "$T/out.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["labels"] == ["base", "win"] and r["scored_paths"] == 4 and r["unscored_paths"] == 1, r
lo, hi = r["buckets"]
# Sorted by accuracy: 4 (0.1), 2 (0.3) | 3 (0.6), 1 (0.9).
assert lo["paths"] == 2 and hi["paths"] == 2 and lo["min"] == 0.1 and lo["max"] == 0.3 and hi["max"] == 0.9, r
assert abs(lo["agents"]["base"]["sr"] - 100 / 3) < 1e-9 and lo["agents"]["win"]["sr"] == 100, lo
assert lo["agents"]["win"]["episodes"] == 3 and abs(lo["agents"]["win"]["spl"] - 260 / 3) < 1e-9, lo
assert abs(lo["sr_minus_first"]["win"] - 200 / 3) < 1e-9, lo
assert abs(lo["hidden_share"] - 0.3) < 1e-9 and abs(hi["hidden_share"] - 0.2) < 1e-9, r
assert abs(hi["agents"]["base"]["sr_se"] - (50 * 50 / 2) ** 0.5) < 1e-9, hi
assert hi["agents"]["base"]["sr"] == 50 and hi["agents"]["win"]["sr"] == 0 and hi["sr_minus_first"]["win"] == -50, hi
assert r["unscored"]["base"] == {"episodes": 1, "sr": 100, "sr_se": 0, "spl": 50} and r["unscored"]["win"]["sr"] == 0, r
assert r["overall"]["base"]["episodes"] == 6 and r["overall"]["base"]["sr"] == 50, r
assert r["overall"]["win"]["episodes"] == 6 and r["overall"]["win"]["sr"] == 50, r
PY
# By hidden accuracy the order is 1 (0.2), 3 (0.4) | 4 (0.6), 2 (0.8).
python3 "$SCRIPT" --paths "$T/paths.jsonl" --buckets 2 --field hidden_accuracy --run "base=$T/base.jsonl" --json > "$T/hidden.json"
python3 -c "import json, sys; b = json.load(open(sys.argv[1]))['buckets']; sys.exit(0 if b[0]['agents']['base']['sr'] == 50 and abs(b[1]['agents']['base']['sr'] - 100 / 3) < 1e-9 else 1)" "$T/hidden.json"
python3 "$SCRIPT" --paths "$T/paths.jsonl" --buckets 2 --run "base=$T/base.jsonl" --run "win=$T/win_a.jsonl" | grep -q "^all  *5 "
fails() {  # fails MESSAGE ARGS...: the script exits 1 and prints MESSAGE
  local message="$1"; shift
  if python3 "$SCRIPT" "$@" 2> "$T/err.txt"; then echo "FAIL: $* was accepted"; exit 1; fi
  grep -qF -- "$message" "$T/err.txt" || { echo "FAIL: expected '$message', got: $(cat "$T/err.txt")"; exit 1; }
}
{ cat "$T/base.jsonl"; line 99_0 100 100; } > "$T/foreign.jsonl"
fails "foreign.jsonl: line 7: instr_id '99_0': path '99' is not in" --paths "$T/paths.jsonl" --run "base=$T/foreign.jsonl"
{ cat "$T/paths.jsonl"; path '["8"]' 1.5 0.5 10; } > "$T/bad_paths.jsonl"
fails "bad_paths.jsonl: line 6: not a path line" --paths "$T/bad_paths.jsonl" --run "base=$T/base.jsonl"
fails "--buckets 9: more buckets than the 4 scored paths" --paths "$T/paths.jsonl" --buckets 9 --run "base=$T/base.jsonl"
fails "give LABEL=EPISODES.jsonl" --paths "$T/paths.jsonl" --run "$T/base.jsonl"
echo "ok"
