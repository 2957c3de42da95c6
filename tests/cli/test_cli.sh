#!/usr/bin/env bash
# CLI contract tests: the documented command shapes, JSON keys, --help everywhere, and bad
# input answered by a non-zero exit with one line on stderr. Runs on the checked-in tiny
# dataset root, so it needs no shared data. Usage: test_cli.sh WINNAV_BINARY SOURCE_DIR
set -u
W="$1"
D="$2/tests/data/good"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0
passes=0
check() {  # check NAME CONDITION...
  local name="$1"; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
one_error_line() {  # one_error_line EXPECTED_SUBSTRING COMMAND...: non-zero exit, one line
  local want="$1"; shift
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  [ "$rc" -ne 0 ] && [ "$(wc -l <"$T/err")" -eq 1 ] && grep -q -- "$want" "$T/err" || {
    echo "  rc=$rc stderr: $(cat "$T/err")"; return 1; }
}
json_keys() {  # json_keys FILE KEY...: the file is one JSON object with exactly these keys
  python3 - "$@" <<'PY'
import json, sys
obj = json.load(open(sys.argv[1]))
sys.exit(0 if list(obj.keys()) == sys.argv[2:] else 1)
PY
}
same_but_labels() {  # same_but_labels A B RULE_A RULE_B: two eval JSONs alike but for their "labels"
  python3 - "$@" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
ok = a.pop("labels") == sys.argv[3] and b.pop("labels") == sys.argv[4] and a == b
sys.exit(0 if ok else 1)
PY
}

for cmd in "" "sim" "sim inspect" "agent" "agent run" "eval" "baselines" "bench" "bench env" "bench eval" \
           "bench world" "bench features" "world" "world generate" "world render" "world plan" "world stats" \
           "world calibrate" "features" "features build" "features train-cnn" "features eval-cnn" "features info" "features convert" \
           "knowledge" "knowledge build" "knowledge adjacency" "knowledge map" "knowledge score" \
           "locality" "locality train" "locality eval" "locality show" "bench locality" "tokenize" \
           "train" "demo" "bench agent" "bench train" "augment" "results" "results collect" "results table" \
           "results pick" "results readme" "results curves" "report" "export" "import" "average"; do
  # shellcheck disable=SC2086
  check "--help for '$cmd'" "$W" $cmd --help >/dev/null
done
# Three programs (apps/winnav/CMakeLists.txt): this one links no OpenCV, HDF5 or LibTorch,
# winnav-world no HDF5 or LibTorch; each lists every command and hands those it does not run to
# the program beside it that does.
FULL="$(dirname "$W")/winnav-torch"
WORLD="$(dirname "$W")/winnav-world"
for group in "" bench features; do
  for program in "$W" "$WORLD"; do
    # shellcheck disable=SC2086
    check "$(basename "$program") $group lists the commands winnav-torch's has" \
      bash -c "diff <('$program' $group --help | sed -n '/^Subcommands:/,\$p') <('$FULL' $group --help | sed -n '/^Subcommands:/,\$p')"
  done
done
check "winnav loads no OpenCV, HDF5 or LibTorch" bash -c "! ldd '$W' | grep -E 'libtorch|libc10|hdf5|opencv'"
check "winnav-world loads no HDF5 or LibTorch" bash -c "! ldd '$WORLD' | grep -E 'libtorch|libc10|hdf5'"
check "a world command is run by winnav-world" bash -c "'$W' world generate --help | grep -q -- '--houses'"
check "a model command is run by winnav-torch" bash -c "'$W' train --help | grep -q -- '--iterations'"
cp "$W" "$T/winnav-alone"
check "a model command without winnav-torch: one error naming it" one_error_line "winnav-torch" "$T/winnav-alone" train --data x

# --help shows what an option left out means: the bound value, or bench train's own count.
check "--help shows defaults" bash -c "'$W' agent run --help | grep -q -- '--split TEXT=val_unseen' && '$W' world generate --help | grep -q -- '--seed UINT:NONNEGATIVE=0' && '$W' bench train --help | grep -q -- '--iterations INT:>= 1=20 '"

check "agent run shortest r2r" "$W" agent run --agent shortest --data "$D" --task r2r --split val_seen --out "$T/r2r.json" 2>/dev/null
check "eval --json r2r" bash -c "'$W' eval --data '$D' --task r2r --split val_seen --preds '$T/r2r.json' --json > '$T/r2r_eval.json'"
check "r2r json keys" json_keys "$T/r2r_eval.json" tl ne sr osr spl ndtw sdtw cls task split episodes
check "shortest scores SR 100" python3 -c "import json,sys; m=json.load(open('$T/r2r_eval.json')); sys.exit(0 if m['sr']==100 and m['spl']==100 else 1)"
check "per-episode jsonl" bash -c "'$W' eval --data '$D' --task r2r --split val_seen --preds '$T/r2r.json' --per-episode '$T/ep.jsonl' >/dev/null && [ \$(wc -l < '$T/ep.jsonl') -eq \$(python3 -c \"import json; print(len(json.load(open('$T/r2r.json'))))\") ]"
check "eval --rooms: the shortest agent stops in the goal's room" bash -c "'$W' eval --data '$D' --task r2r --split val_seen --preds '$T/r2r.json' --rooms --json | python3 -c \"import json,sys; r=json.load(sys.stdin)['rooms']; sys.exit(0 if r['episodes']==5 and r['same_room']==100 and r['same_type']==100 and r['sr_in_room']==100 else 1)\""
cp -r "$D" "$T/noregions" && rm -r "$T/noregions/regions"
check "eval --rooms without room labels: one error naming the file" one_error_line "regions/vp2room_label.json" "$W" eval --data "$T/noregions" --task r2r --split val_seen --preds "$T/r2r.json" --rooms
split_sum=$(md5sum < "$D/R2R/R2R_val_seen.json")
check "agent run refuses to overwrite its split" one_error_line "an input of this command" "$W" agent run --agent shortest --data "$D" --split val_seen --out "$D/R2R/R2R_val_seen.json"
check "eval --per-episode refuses the predictions" one_error_line "an input of this command" "$W" eval --data "$D" --split val_seen --preds "$T/r2r.json" --per-episode "$T/r2r.json"
check "a rule agent refuses --instructions" one_error_line "needs a trained agent" "$W" agent run --agent shortest --data "$D" --split val_seen --instructions none --out "$T/none.json"
check "outputs never land in the input folders" one_error_line "a folder of the dataset's inputs" "$W" agent run --agent shortest --data "$D" --split val_seen --out "$D/connectivity/p.json"
check "inputs unchanged" bash -c "[ \"\$(md5sum < '$D/R2R/R2R_val_seen.json')\" = '$split_sum' ] && python3 -c \"import json; json.load(open('$T/r2r.json'))\""
check "agent run random reverie" "$W" agent run --agent random --seed 3 --data "$D" --task reverie --split val_seen --out "$T/rev.json" 2>/dev/null
check "eval --json reverie" bash -c "'$W' eval --data '$D' --task reverie --split val_seen --preds '$T/rev.json' --json > '$T/rev_eval.json'"
check "reverie json keys" json_keys "$T/rev_eval.json" sr osr spl rgs rgspl tl task split episodes
check "sim inspect json" bash -c "'$W' sim inspect --data '$D' --scan tiny --viewpoint aaa --heading 0.1 --elevation 0.3 > '$T/inspect.json'"
check "sim inspect keys" json_keys "$T/inspect.json" viewIndex heading elevation navigable candidates
check "sim inspect snaps" python3 -c "import json,sys; s=json.load(open('$T/inspect.json')); sys.exit(0 if s['viewIndex']==24 and s['heading']==0 and s['navigable'][0]['viewpointId']=='aaa' else 1)"

check "unknown agent" one_error_line "foo" "$W" agent run --agent foo --data "$D" --out "$T/x.json"
check "unknown flag" one_error_line "bogus" "$W" eval --data "$D" --preds "$T/r2r.json" --bogus
check "missing preds file" one_error_line "nope.json" "$W" eval --data "$D" --task r2r --split val_seen --preds "$T/nope.json"
printf '[{"instr_id": "7_0", "trajectory": [["aaa", 0, 0]]}, ' > "$T/trunc.json"
check "truncated preds file" one_error_line "trunc.json" "$W" eval --data "$D" --task r2r --split val_seen --preds "$T/trunc.json"
check "unknown split" one_error_line "no such split" "$W" eval --data "$D" --task r2r --split val_unseen --preds "$T/r2r.json"
check "bad data root" one_error_line "not a directory" "$W" baselines --data "$T/missing"
check "unknown viewpoint" one_error_line "zzz" "$W" sim inspect --data "$D" --scan tiny --viewpoint zzz --heading 0 --elevation 0
python3 - "$T/r2r.json" "$T/bad_edge.json" <<'PY'
import json, sys
preds = json.load(open(sys.argv[1]))
preds[0]["trajectory"] = [["aaa", 0, 0], ["ccc", 0, 0]]  # aaa-ccc is no edge of scan tiny
json.dump(preds, open(sys.argv[2], "w"))
PY
check "submission with a bad move" one_error_line "moves from 'aaa' to 'ccc'" "$W" eval --data "$D" --task r2r --split val_seen --preds "$T/bad_edge.json"
check "writer leaves nothing on failure" bash -c "! '$W' agent run --agent shortest --data '$D' --task r2r --split val_seen --out '$T/no/such/dir/p.json' 2>/dev/null && [ ! -e '$T/no/such/dir/p.json' ]"

# The procedural world: generate a small one, then every foundation command runs on it.
check "world generate" bash -c "'$W' world generate --out '$T/world' --houses 4 --seed 2 > '$T/gen.txt' 2>&1"
check "world generate over a world needs --force" one_error_line "give --force" "$W" world generate --out "$T/world" --houses 4 --seed 2
check "world layout" test -f "$T/world/connectivity/scans.txt" -a -f "$T/world/R2R/R2R_val_unseen.json" -a -f "$T/world/REVERIE/objpos.json" -a -f "$T/world/regions/vp2room_label.json" -a -f "$T/world/world.json"
check "world stats" bash -c "'$W' world stats --data '$T/world' | grep -q 'Jensen-Shannon'"
SCAN=$(head -1 "$T/world/connectivity/scans.txt")
VP=$(python3 -c "import json; print(json.load(open('$T/world/connectivity/${SCAN}_connectivity.json'))[0]['image_id'])")
PID=$(python3 -c "import json; print([e['path_id'] for e in json.load(open('$T/world/R2R/R2R_train.json')) if e['scan'] == '$SCAN'][0])")
check "world plan with a path" bash -c "'$W' world plan --data '$T/world' --scan $SCAN --path-id $PID --out '$T/plan.png' >/dev/null 2>&1 && python3 -c \"import sys; sys.exit(0 if open('$T/plan.png','rb').read(8) == b'\\x89PNG\\r\\n\\x1a\\n' else 1)\""
check "world render panorama" bash -c "'$W' world render --data '$T/world' --scan $SCAN --viewpoint $VP --out '$T/pano.png' 2>/dev/null && test -s '$T/pano.png'"
check "world render one view" bash -c "'$W' world render --data '$T/world' --scan $SCAN --viewpoint $VP --view 13 --out '$T/view.png' 2>/dev/null && test -s '$T/view.png'"
check "baselines on the world" bash -c "'$W' baselines --data '$T/world' --json 2>/dev/null | python3 -c \"import json,sys; d=json.load(sys.stdin); sys.exit(0 if d['r2r']['shortest']['sr']==100 and d['reverie']['shortest']['sr']==100 else 1)\""
check "sim inspect on the world" bash -c "'$W' sim inspect --data '$T/world' --scan $SCAN --viewpoint $VP --heading 0 --elevation 0 > /dev/null"
check "world render unknown viewpoint" one_error_line "zzz" "$W" world render --data "$T/world" --scan "$SCAN" --viewpoint zzz --out "$T/x.png"
check "world plan unknown path" one_error_line "no R2R path" "$W" world plan --data "$T/world" --scan "$SCAN" --path-id 987654 --out "$T/x.png"
# Flags come from the configs' field lists: their ranges are checked before any work.
check "world render width out of range" one_error_line "width" "$W" world render --data "$T/world" --scan "$SCAN" --viewpoint "$VP" --width 0 --out "$T/x.png"
check "features train-cnn epochs out of range" one_error_line "epochs" "$W" features train-cnn --data "$T/world" --epochs 0 --out "$T/x.pt"
check "knowledge build unknown check" one_error_line "sift" "$W" knowledge build --data "$T/world" --check sift
check "help shows config defaults" bash -c "'$W' knowledge build --help | grep -q 'cell FLOAT:in (0, 10\]=0.5'"
# Features: semantic sensor on the world, info, conversions, and bad files.
check "features build semantic" bash -c "'$W' features build --data '$T/world' --kind semantic --noise 0.1 --seed 4 --out '$T/world/features/sem.hdf5' > /dev/null 2>&1"
check "features info" bash -c "'$W' features info '$T/world/features/sem.hdf5' | grep -q 'shape     \[36, 74\]'"
check "features convert to tsv and back" bash -c "'$W' features convert '$T/world/features/sem.hdf5' '$T/sem.tsv' >/dev/null && '$W' features convert '$T/sem.tsv' '$T/sem2.h5' >/dev/null && '$W' features info '$T/sem2.h5' | grep -q 'viewpoints'"
check "bench features lookup" bash -c "'$W' bench features --features '$T/world/features/sem.hdf5' | grep -q 'lookup latency'"
printf 'not hdf5' > "$T/bad.hdf5"
# Python's h5py reads a winnav feature file the common way, and winnav reads a depth-less
# [36, D] file written by h5py (as another codebase's CLIP/ViT features would be); only the
# Locality Predictor refuses it, saying why.
if /usr/bin/python3 -c "import h5py" 2>/dev/null; then
  check "h5py iterates a feature file" /usr/bin/python3 -c "
import h5py, sys
f = h5py.File('$T/world/features/sem.hdf5', 'r')
feats = {k: f[k][...] for k in f}
ok = feats and all(v.shape == (36, 74) for v in feats.values()) and all(f[k].attrs['depth_m'].shape == (36,) for k in f)
sys.exit(0 if ok else 1)"
  check "h5py writes a depth-less file" /usr/bin/python3 -c "
import h5py, numpy
src = h5py.File('$T/world/features/sem.hdf5', 'r')
with h5py.File('$T/vit.h5', 'w') as out:
    for k in src: out[k] = numpy.random.default_rng(0).standard_normal((36, 16)).astype(numpy.float32)"
  check "features info on the h5py file" bash -c "'$W' features info '$T/vit.h5' | grep -q 'shape     \[36, 16\]'"
  check "the predictor refuses it for want of depth" one_error_line "egocentric mapper" "$W" locality train --data "$T/world" --features "$T/vit.h5" --epochs 1 --out "$T/vitloc"
else
  echo "SKIP h5py checks: Debian's python3-h5py is not installed (scripts/setup.sh installs it)"
fi
check "features info on a broken file" one_error_line "not an HDF5 file" "$W" features info "$T/bad.hdf5"
check "features build cnn without a model" one_error_line "train-cnn" "$W" features build --data "$T/world" --kind cnn --out "$T/x.hdf5"
check "features build noise out of range" one_error_line "noise" "$W" features build --data "$T/world" --noise 2 --out "$T/x.hdf5"

# Locality Knowledge from labels, the heat map and a locality map.
check "knowledge build from labels" bash -c "'$W' knowledge build --data '$T/world' --grid 7 > '$T/kb.txt' 2>&1 && test -s '$T/world/knowledge/knowledge.json' -a -s '$T/world/knowledge/adjacency.png' -a -s '$T/world/knowledge/locality_maps.bin'"
check "knowledge build prints the known cells" grep -q "known cells by ring from the agent (labelled graphs: nearest): 100.0 % 100.0 % 100.0 % 100.0 %" "$T/kb.txt"
check "knowledge adjacency" bash -c "'$W' knowledge adjacency --data '$T/world' --out '$T/adj.png' > /dev/null && test -s '$T/adj.png'"
check "knowledge map" bash -c "'$W' knowledge map --data '$T/world' --scan $SCAN --viewpoint $VP --heading 0.5 --out '$T/map.png' > /dev/null && test -s '$T/map.png'"
check "knowledge map even grid" one_error_line "odd" "$W" knowledge map --data "$T/world" --scan "$SCAN" --viewpoint "$VP" --heading 0 --grid 4 --out "$T/x.png"
check "knowledge score without a model" one_error_line "train-cnn" "$W" knowledge score --data "$T/world"

# The Locality Predictor: a two-epoch run, its evaluation as JSON, a picture, bad arguments.
check "locality train" bash -c "'$W' locality train --data '$T/world' --features sem --epochs 2 --max-train-paths 8 --hidden 32 --out '$T/loc' > '$T/loc.txt' 2>&1 && grep -q 'prior-only' '$T/loc.txt' && test -s '$T/loc/best.pt'"
check "locality eval --json" bash -c "'$W' locality eval --data '$T/world' --run '$T/loc' --split val_seen --json > '$T/loc.json'"
check "locality eval keys" json_keys "$T/loc.json" run data labels split trajectories steps predictor prior_only visible_only prior_only_true_room by_ring
check "locality eval by_ring: one entry per ring of the 5x5 map, every ring known on floor plans" python3 -c "import json,sys; r=json.load(open('$T/loc.json'))['by_ring']; sys.exit(0 if [k['ring'] for k in r] == [0, 1, 2] and all(k['known_share'] == 1 for k in r) and sum(k['predictor']['cells'] for k in r) == json.load(open('$T/loc.json'))['predictor']['cells'] else 1)"
check "locality eval --per-path: one line per path of the split, together the whole score" bash -c "'$W' locality eval --data '$T/world' --run '$T/loc' --split val_seen --json --per-path '$T/loc_paths.jsonl' > '$T/loc_pp.json' && python3 -c \"
import json, sys
r = json.load(open(sys.argv[1]))['predictor']
ps = [json.loads(l) for l in open(sys.argv[2])]
ids = [i for p in ps for i in p['ids']]
episodes = json.load(open(sys.argv[3]))
assert len(ids) == len(set(ids)) and set(ids) == {str(e['path_id']) for e in episodes}, (ids, len(episodes))
assert sum(p['cells'] for p in ps) == r['cells'] and sum(p['hidden_cells'] for p in ps) == r['hidden_cells'], r
assert abs(sum(p['accuracy'] * p['cells'] for p in ps) / r['cells'] - r['accuracy']) < 1e-9, r
assert all(p['scan'] and p['steps'] >= 2 and 0 <= p['accuracy'] <= 1 for p in ps), ps
\" '$T/loc_pp.json' '$T/loc_paths.jsonl' '$T/world/R2R/R2R_val_seen.json'"
check "locality eval prints the ring table" bash -c "'$W' locality eval --data '$T/world' --run '$T/loc' --split val_seen | grep -q '^by ring'"
check "locality eval --labels (no effect on floor plans)" bash -c "'$W' locality eval --data '$T/world' --run '$T/loc' --split val_seen --labels extent --json > '$T/loc_extent.json'"
check "locality eval --labels: the same scores, the rule named" same_but_labels "$T/loc.json" "$T/loc_extent.json" nearest extent
check "locality eval bad --labels" one_error_line "walls" "$W" locality eval --data "$T/world" --run "$T/loc" --labels walls
check "locality show" bash -c "'$W' locality show --data '$T/world' --run '$T/loc' --scan $SCAN --viewpoint $VP --heading 1 --out '$T/loc.png' > /dev/null && test -s '$T/loc.png'"
check "locality train resume keeps epochs" bash -c "'$W' locality train --data '$T/world' --resume --out '$T/loc' > '$T/loc2.txt' 2>&1 && grep -q '\"epoch\": *2' '$T/loc/last.json'"
check "locality train bad grids" one_error_line "odd grid" "$W" locality train --data "$T/world" --features sem --grids 3,4 --out "$T/x"
check "locality train missing features" one_error_line "nope.hdf5" "$W" locality train --data "$T/world" --features nope --out "$T/x"
check "locality eval without a run" one_error_line "config.json" "$W" locality eval --data "$T/world" --run "$T/none"
check "bench locality" bash -c "'$W' bench locality --grid 3 | grep -q 'batch 32'"

# A navigation agent: two training iterations, its submission, the official metrics, bad input.
printf '[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\nthe\n' > "$T/agentvocab.txt"
check "train tdstp" bash -c "'$W' train --data '$T/world' --features sem --agent tdstp --iterations 2 --validate-every 2 --max-eval 6 --vocab '$T/agentvocab.txt' --out '$T/agent' > '$T/train.txt' 2>&1 && grep -q 'best model' '$T/train.txt' && test -s '$T/agent/report.json' -a -s '$T/agent/last.optim.pt'"
check "agent run --run" bash -c "'$W' agent run --run '$T/agent' --data '$T/world' --split val_seen --out '$T/agent.json' 2>/dev/null && test -s '$T/agent.json'"
check "agent run --locality without --run" one_error_line "needs a trained WIN agent" "$W" agent run --data "$T/world" --split val_seen --locality "$T/loc" --out "$T/x.json"
check "agent run --room-prior-eps on an agent without a map" one_error_line "no map fusion" "$W" agent run --run "$T/agent" --data "$T/world" --split val_seen --room-prior-eps 0.5 --out "$T/x.json"
check "a rule agent refuses --room-prior-eps" one_error_line "needs a trained WIN agent" "$W" agent run --agent shortest --data "$T/world" --split val_seen --room-prior-eps 0.5 --out "$T/x.json"
check "agent run --locality on an agent without a map" one_error_line "reads no locality map" "$W" agent run --run "$T/agent" --data "$T/world" --split val_seen --locality "$T/loc" --out "$T/x.json"
check "eval of a trained agent" bash -c "'$W' eval --data '$T/world' --split val_seen --preds '$T/agent.json' --json > '$T/agent_eval.json'"
# The agent to PyTorch and back (train/Interop.h): export, torch.load where python3-torch is,
# import into a new run folder whose agent takes the same trajectories.
check "export" bash -c "'$W' export --run '$T/agent' --out '$T/agent_sd.pt' | grep -q 'as bert.\* Hugging Face names' && test -s '$T/agent_sd.pt.json'"
check "export into the run folder refused" one_error_line "inside the run folder" "$W" export --run "$T/agent" --out "$T/agent/sd.pt"
if /usr/bin/python3 -c 'import torch' 2>/dev/null; then
  check "torch.load reads the export with Hugging Face names" /usr/bin/python3 - "$T/agent_sd.pt" <<'PY'
import sys, torch
sd = torch.load(sys.argv[1])
assert isinstance(sd, dict) and all(torch.is_tensor(v) for v in sd.values()), type(sd)
assert "bert.embeddings.word_embeddings.weight" in sd and "bert.encoder.layer.0.attention.self.query.weight" in sd
assert not any(k.startswith("text.") for k in sd), [k for k in sd if k.startswith("text.")][:3]
# Changed in Python and saved the usual way, for import below.
sd["action_head.0.bias"] = sd["action_head.0.bias"] + 0.0
torch.save(sd, sys.argv[1] + ".py.pt")
PY
else
  echo "skipped: torch.load of the export (no python3-torch at /usr/bin/python3)"
  cp "$T/agent_sd.pt" "$T/agent_sd.pt.py.pt"
fi
check "import" bash -c "'$W' import --state-dict '$T/agent_sd.pt.py.pt' --run '$T/agent' --out '$T/agent2' | grep -q 'imported' && test -s '$T/agent2/best.pt'"
check "the imported agent takes the same trajectories" bash -c "'$W' agent run --run '$T/agent2' --data '$T/world' --split val_seen --out '$T/agent2.json' 2>/dev/null && cmp -s '$T/agent.json' '$T/agent2.json'"
check "import over a run refused" one_error_line "not empty" "$W" import --state-dict "$T/agent_sd.pt" --run "$T/agent" --out "$T/agent2"
check "import into a run of another model" one_error_line "has no tensor" "$W" import --state-dict "$T/agent_sd.pt" --run "$T/loc" --out "$T/agent3"
# average: the mean of a run and its imported copy is the same agent, which takes the same paths.
check "average" bash -c "'$W' average --run '$T/agent' --run '$T/agent2' --out '$T/soup' | grep -q 'averaged' && test -s '$T/soup/average.json'"
check "the average of equal agents takes the same trajectories" bash -c "'$W' agent run --run '$T/soup' --data '$T/world' --split val_seen --out '$T/soup.json' 2>/dev/null && cmp -s '$T/agent.json' '$T/soup.json'"
check "average of one run" one_error_line "two or more" "$W" average --run "$T/agent" --out "$T/soup1"
check "average with a predictor run" one_error_line "config.json" "$W" average --run "$T/agent" --run "$T/loc" --out "$T/soup2"
check "eval keys of a trained agent" json_keys "$T/agent_eval.json" tl ne sr osr spl ndtw sdtw cls task split episodes
check "train --nproc 2" bash -c "'$W' train --data '$T/world' --features sem --agent tdstp --iterations 2 --validate-every 2 --max-eval 6 --vocab '$T/agentvocab.txt' --nproc 2 --out '$T/agent2' > '$T/train2.txt' 2>&1 && grep -q '2 ranks of 8' '$T/train2.txt' && grep -q 'best model' '$T/train2.txt' && test -f '$T/agent2/rank1.log' && grep -q '\"iteration\": *2' '$T/agent2/last.json'"
check "bench train phase table" bash -c "'$W' bench train --data '$T/world' --features sem --iterations 2 --max-eval 4 --vocab '$T/agentvocab.txt' 2>/dev/null | grep -q 'model: cross-modal layers'"
# REVERIE (issue 19): a trained agent's submission carries predObjId in the leaderboard's
# schema, scores through eval --task reverie, and a run answers only for its own task.
check "train --task reverie" bash -c "'$W' train --data '$T/world' --features sem --task reverie --agent tdstp --iterations 2 --validate-every 2 --max-eval 6 --vocab '$T/agentvocab.txt' --out '$T/ragent' > '$T/rtrain.txt' 2>&1 && grep -q 'RGS' '$T/rtrain.txt' && test -s '$T/ragent/report.json'"
check "agent run --run --task reverie" bash -c "'$W' agent run --run '$T/ragent' --data '$T/world' --task reverie --split val_seen --out '$T/ragent.json' 2>/dev/null"
check "reverie submission schema" python3 - "$T/ragent.json" <<'PY'
import json, sys
entries = json.load(open(sys.argv[1]))
assert isinstance(entries, list) and entries
for e in entries:
    assert set(e) == {"instr_id", "trajectory", "predObjId"}, sorted(e)
    assert isinstance(e["instr_id"], str) and isinstance(e["predObjId"], int) and not isinstance(e["predObjId"], bool)
    assert all(isinstance(p, list) and len(p) == 3 and isinstance(p[0], str) for p in e["trajectory"])
PY
check "agent run --stop-needs-mention of a trained REVERIE agent" bash -c "'$W' agent run --run '$T/ragent' --data '$T/world' --task reverie --split val_seen --stop-needs-mention --out '$T/ragent_gate.json' 2>/dev/null && '$W' eval --data '$T/world' --task reverie --split val_seen --preds '$T/ragent_gate.json' --json | python3 -c \"import json,sys; m=json.load(sys.stdin); sys.exit(0 if m['episodes'] > 0 and m['tl'] >= 0 else 1)\""
check "a rule agent refuses --stop-needs-mention" one_error_line "needs a trained REVERIE agent" "$W" agent run --agent shortest --data "$D" --task reverie --split val_seen --stop-needs-mention --out "$T/gate_rule.json"
check "eval --task reverie of a trained agent" bash -c "'$W' eval --data '$T/world' --task reverie --split val_seen --preds '$T/ragent.json' --json > '$T/ragent_eval.json'"
check "reverie eval keys of a trained agent" json_keys "$T/ragent_eval.json" sr osr spl rgs rgspl tl task split episodes
check "a REVERIE run refuses R2R" one_error_line "trained on reverie" "$W" agent run --run "$T/ragent" --data "$T/world" --task r2r --split val_seen --out "$T/x.json"
check "train --max-minutes negative" one_error_line "max-minutes" "$W" train --data "$T/world" --features sem --max-minutes -1 --vocab "$T/agentvocab.txt" --out "$T/x"
check "train --resume past the end" bash -c "'$W' train --data '$T/world' --out '$T/agent' --resume > /dev/null 2>&1"
check "train win-stp without a predictor" one_error_line "--locality" "$W" train --data "$T/world" --features sem --agent win-stp --vocab "$T/agentvocab.txt" --out "$T/x"
check "train missing features" one_error_line "nope.hdf5" "$W" train --data "$T/world" --features nope --vocab "$T/agentvocab.txt" --out "$T/x"
check "train --map-dropout on an agent without a map" one_error_line "reads no locality map" "$W" train --data "$T/world" --features sem --agent tdstp --map-dropout 0.3 --vocab "$T/agentvocab.txt" --out "$T/x"
check "train --map-dropout 1" one_error_line "--map-dropout: must be in" "$W" train --data "$T/world" --features sem --agent win-stp --map-dropout 1 --vocab "$T/agentvocab.txt" --out "$T/x"
# Augmented instructions, mixed into training; the results files and their README blocks.
check "augment" bash -c "'$W' augment --data '$T/world' --out '$T/aug.json' --paths 20 2>/dev/null | grep -q 'train scans' && test -s '$T/aug.json'"
check "augment --paths 0" one_error_line "paths" "$W" augment --data "$T/world" --out "$T/x.json" --paths 0
check "train --aug" bash -c "'$W' train --data '$T/world' --features sem --agent tdstp --iterations 2 --validate-every 2 --max-eval 6 --vocab '$T/agentvocab.txt' --aug '$T/aug.json' --aug-ratio 0.5 --lr-schedule cosine --out '$T/agentaug' > '$T/trainaug.txt' 2>&1 && grep -q 'augmented (4 per iteration)' '$T/trainaug.txt' && test -s '$T/agentaug/sessions.jsonl'"
check "train --aug missing" one_error_line "winnav augment" "$W" train --data "$T/world" --features sem --vocab "$T/agentvocab.txt" --aug "$T/none.json" --out "$T/x"
check "augment --task reverie" bash -c "'$W' augment --data '$T/world' --task reverie --out '$T/raug.json' --paths 20 > /dev/null 2>&1"
check "augmented REVERIE items: ids, goal objects, train houses" python3 - "$T/raug.json" "$T/world/REVERIE/REVERIE_val_unseen.json" <<'PY'
import json, sys
items, held = json.load(open(sys.argv[1])), {e["scan"] for e in json.load(open(sys.argv[2]))}
assert items, "no items"
for e in items:
    assert e["id"] == "%d_%d" % (e["path_id"], e["objId"]), e["id"]
    assert 5 <= len(e["path"]) <= 7 and e["instructions"] and e["scan"] not in held, e
PY
check "train --task reverie --aug" bash -c "'$W' train --data '$T/world' --features sem --task reverie --agent tdstp --iterations 2 --validate-every 2 --max-eval 6 --vocab '$T/agentvocab.txt' --aug '$T/raug.json' --out '$T/ragentaug' > '$T/trainraug.txt' 2>&1 && grep -q 'augmented (4 per iteration)' '$T/trainraug.txt'"
check "train --task reverie --aug of R2R paths" one_error_line "--task r2r" "$W" train --data "$T/world" --features sem --task reverie --aug "$T/aug.json" --vocab "$T/agentvocab.txt" --out "$T/x"
check "train --aug of REVERIE items" one_error_line "--task reverie" "$W" train --data "$T/world" --features sem --aug "$T/raug.json" --vocab "$T/agentvocab.txt" --out "$T/x"
check "train --init of another shape" one_error_line "--init" "$W" train --data "$T/world" --features sem --agent vlnbert --iterations 1 --vocab "$T/agentvocab.txt" --init "$T/agent/best.pt" --out "$T/x2"
check "results collect" bash -c "'$W' results collect --out '$T/res/main.json' --run 'TD-STP=$T/agent' --run 'TD-STP + aug=$T/agentaug' > /dev/null"
check "results file keys" json_keys "$T/res/main.json" caption experiment rows
check "results table" bash -c "'$W' results table '$T/res/main.json' | grep -q '| TD-STP + aug | val_unseen | 2 | 1 |'"
printf '# r\n<!-- results:main -->\nstale\n<!-- /results:main -->\n' > "$T/README.md"
check "results readme --check on a stale table" one_error_line "differ" "$W" results readme --readme "$T/README.md" --results "$T/res" --check
check "results readme" bash -c "'$W' results readme --readme '$T/README.md' --results '$T/res' > /dev/null && '$W' results readme --readme '$T/README.md' --results '$T/res' --check > /dev/null"
check "results pick" bash -c "'$W' results pick --results '$T/res' --out '$T/res/picked.json' --split val_unseen --row 'main=TD-STP + aug' > /dev/null && grep -q '\"from\": \"main\"' '$T/res/picked.json'"
check "results pick of an unknown label" one_error_line "has no row labelled 'nope'" "$W" results pick --results "$T/res" --out "$T/x.json" --row "main=nope"
check "results pick bad --row" one_error_line "is not FROM=LABEL" "$W" results pick --results "$T/res" --out "$T/x.json" --row "main"
check "results curves" bash -c "'$W' results curves --run '$T/agent' --out '$T/curves.png' > /dev/null && test -s '$T/curves.png'"
check "results collect --run-val-seen and --run-last" bash -c "'$W' results collect --out '$T/res/sel.json' --run-val-seen 'seen=$T/agent' --run-last 'last=$T/agent' > /dev/null && grep -q 'log.jsonl@2 (best val_seen SPL)' '$T/res/sel.json' && grep -q 'log.jsonl@2 (last validation)' '$T/res/sel.json'"
check "results collect mixing choices in one label" one_error_line "scored at different validations" "$W" results collect --out "$T/x.json" --run "L=$T/agent" --run-last "L=$T/agent"
check "train --select val_seen" bash -c "'$W' train --data '$T/world' --features sem --agent tdstp --iterations 1 --validate-every 1 --max-eval 6 --vocab '$T/agentvocab.txt' --select val_seen --out '$T/agentsel' > /dev/null 2>&1 && grep -q 'best val_seen SPL' '$T/agentsel/config.json'"
check "train --select of another split" one_error_line "--select" "$W" train --data "$T/world" --features sem --select test --out "$T/x"
check "results collect bad --run" one_error_line "LABEL=RUN_DIR" "$W" results collect --out "$T/x.json" --run "$T/agent"
check "results collect --rescored of two parts" one_error_line "is not LABEL=RUN_DIR:VAL_SEEN_EVAL:VAL_UNSEEN_EVAL" "$W" results collect --out "$T/x.json" --rescored "L=$T/agent:$T/x.json"
check "results collect --rescored of five parts" one_error_line "is not LABEL=RUN_DIR:VAL_SEEN_EVAL:VAL_UNSEEN_EVAL" "$W" results collect --out "$T/x.json" --rescored "L=$T/agent:a:b:gt:more"
# The demo checks earlier runs in --out before any work; the error also shows its default
# budget: 3000 iterations with --data, 600 on the procedural world.
mkdir -p "$T/demo/runs/tdstp/seed0" "$T/demop/runs/tdstp/seed0"
cp "$T/agent/config.json" "$T/demo/runs/tdstp/seed0/" && cp "$T/agent/config.json" "$T/demop/runs/tdstp/seed0/"
check "demo refuses a run of another length" one_error_line "train.iterations is 2 but this demo trains 3" \
  "$W" demo --data "$T/world" --out "$T/demo" --iterations 3
check "demo trains 3000 iterations with --data" one_error_line "this demo trains 3000" "$W" demo --data "$T/world" --out "$T/demo"
check "demo trains 600 iterations on the procedural world" one_error_line "this demo trains 600" "$W" demo --out "$T/demop"
# ... and the locality predictor's grid: 9x9 with --data, --grid otherwise ($T/loc is 5x5).
mkdir -p "$T/demog/runs/locality" && cp "$T/loc/config.json" "$T/demog/runs/locality/"
check "demo maps 9x9 with --data" one_error_line "train.grid is 5 but this demo maps 9x9" "$W" demo --data "$T/world" --out "$T/demog"
check "demo --grid refuses a predictor of another grid" one_error_line "this demo maps 7x7" "$W" demo --out "$T/demog" --grid 7
check "demo --grid even" one_error_line "not odd" "$W" demo --out "$T/demog" --grid 4
check "train --resume --iterations extends the run" bash -c "'$W' train --data '$T/world' --out '$T/agent' --resume --iterations 3 > '$T/train3.txt' 2>&1 && grep -q '\"iterations\": *3' '$T/agent/config.json' && grep -q '\"iteration\": *3' '$T/agent/last.json' && grep -q '^tdstp ' '$T/train3.txt'"
check "agent run without a run" one_error_line "config.json" "$W" agent run --run "$T/none" --data "$T/world" --split val_seen --out "$T/x.json"

# The tokenizer on a toy vocabulary: one instruction, standard input, a missing vocabulary.
printf '[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\n##ing\n' > "$T/vocab.txt"
check "tokenize" bash -c "'$W' tokenize --vocab '$T/vocab.txt' --text 'Walking' | grep -qxF '{\"tokens\":[\"walk\",\"##ing\"],\"ids\":[2,4,5,3]}'"
check "tokenize stdin" bash -c "printf 'walk\nwalking x\n' | '$W' tokenize --vocab '$T/vocab.txt' --text - | tail -1 | grep -qxF '{\"tokens\":[\"walk\",\"##ing\",\"[UNK]\"],\"ids\":[2,4,5,1,3]}'"
check "tokenize missing vocabulary" one_error_line "none.txt" "$W" tokenize --vocab "$T/none.txt" --text hi

mkdir -p "$T/mine" && echo keep > "$T/mine/notes.txt"
check "world generate refuses a foreign folder" one_error_line "refusing" "$W" world generate --out "$T/mine" --houses 3
check "foreign file kept" grep -q keep "$T/mine/notes.txt"

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]
