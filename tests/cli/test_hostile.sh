#!/usr/bin/env bash
# The hostile tester's cases (issue 21), replayed through the CLI: deep JSON, damaged and absurd
# checkpoints, a full disk (a file-size limit, `ulimit -f`, stands in for it: writes past it
# fail with EFBIG), inputs named as outputs, endless inputs, repeated builds. Each case must end
# in a non-zero exit with one error line and nothing lost, never a crash, a hang or a silent
# run. Prints one table row per case. Usage: test_hostile.sh WINNAV_BINARY SOURCE_DIR
# (kill -9 at every step of a checkpoint is AgentTrainerFiles.KilledWhileCheckpointing...).
set -u
W="$1"
D="$2/tests/data/good"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0
row() {  # row CASE RESULT STATUS
  printf '| %s | %s | %s |\n' "$1" "$2" "$3"
  [ "$3" = ok ] || failures=$((failures + 1))
}
# expect_error CASE WANT COMMAND...: exit 1 (not a signal), stderr ending in one error line
# holding WANT (progress lines may come before it).
expect_error() {
  local name="$1" want="$2"; shift 2
  timeout -k 10 120 bash -c '"$@"' _ "$@" >"$T/out" 2>"$T/err"
  local rc=$? line
  line=$(tail -n 1 "$T/err" | head -c 160)
  if [ "$rc" -eq 1 ] && [ "$(grep -c 'error' "$T/err")" -eq 1 ] && tail -n 1 "$T/err" | grep -q "^winnav: error: .*$want"; then
    row "$name" "exit 1: ${line//|/\\|}" ok
  else
    row "$name" "exit $rc: ${line//|/\\|}" FAIL
  fi
}
# full_disk KIB COMMAND...: runs COMMAND with files limited to KIB KiB (bash's 1024-byte
# blocks). Its output goes through pipes, which the limit does not cut.
full_disk() {
  local kib="$1"; shift
  ( set -o pipefail
    { (trap '' XFSZ; ulimit -f "$kib"; exec "$@") 2>&1 >&3 3>&- | cat >&2; } 3>&1 | cat )
}
export -f full_disk
no_tmp_left() { [ -z "$(find "$1" -name '*.tmp*' -print -quit)" ]; }
deep_json() { python3 -c "import sys; sys.stdout.write('[' * 100000 + ']' * 100000)" > "$1"; }

echo "| case | result | |"
echo "|---|---|---|"

# A small world, its features and a two-iteration agent run to damage.
"$W" world generate --out "$T/world" --houses 4 --seed 2 >/dev/null 2>&1 || { echo "world generate failed"; exit 1; }
"$W" features build --data "$T/world" --kind semantic --seed 4 --out "$T/world/features/sem.hdf5" >/dev/null 2>&1 ||
  { echo "features build failed"; exit 1; }
printf '[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\nthe\n' > "$T/vocab.txt"
train() { "$W" train --data "$T/world" --features sem --agent tdstp --validate-every 2 --max-eval 6 \
            --vocab "$T/vocab.txt" --threads 1 "$@"; }
export -f train
export W T
train --iterations 2 --out "$T/run" >/dev/null 2>&1 || { echo "train failed"; exit 1; }

# 1. Deep JSON, 100,000 levels, wherever JSON is read.
deep_json "$T/deep.json"
expect_error "eval --preds nested 100,000 deep" "nested more than" "$W" eval --data "$D" --split val_seen --preds "$T/deep.json"
cp -r "$D" "$T/root"
cp "$T/deep.json" "$T/root/R2R/R2R_val_seen.json"
expect_error "R2R split nested 100,000 deep" "nested more than" "$W" agent run --agent shortest --data "$T/root" --split val_seen --out "$T/p.json"
cp -r "$D" "$T/root2"
cp "$T/deep.json" "$T/root2/connectivity/tiny_connectivity.json"
expect_error "connectivity nested 100,000 deep" "nested more than" "$W" agent run --agent shortest --data "$T/root2" --split val_seen --out "$T/p.json"
cp -r "$T/run" "$T/run_deep"
cp "$T/deep.json" "$T/run_deep/last.json"
expect_error "train --resume, last.json nested 100,000 deep" "nested more than" train --out "$T/run_deep" --resume --iterations 4

# 2. Damaged or absurd checkpoints.
set_field() {  # set_field FILE EXPR: rewrites the JSON file with python's `j` changed by EXPR
  python3 -c "import json,sys; f=sys.argv[1]; j=json.load(open(f)); $2; json.dump(j, open(f,'w'))" "$1"
}
fresh() { rm -rf "$T/$1"; cp -r "$T/run" "$T/$1"; }
fresh run_flip
model="$T/run_flip/checkpoints/2/model.pt"
python3 -c "import sys; f=sys.argv[1]; b=bytearray(open(f,'rb').read()); m=len(b)//2; b[m:m+8]=bytes(x^0x5a for x in b[m:m+8]); open(f+'.new','wb').write(b)" "$model"
rm "$model" && mv "$model.new" "$model"
expect_error "8 flipped bytes inside the checkpoint's model" "damaged" train --out "$T/run_flip" --resume --iterations 4
fresh run_it
set_field "$T/run_it/last.json" "j['iteration']=3000000000"
expect_error "last.json iteration 3000000000" "is not an iteration" train --out "$T/run_it" --resume --iterations 4
fresh run_neg
set_field "$T/run_neg/last.json" "j['iteration']=-7"
expect_error "last.json iteration -7" "is not an iteration" train --out "$T/run_neg" --resume --iterations 4
fresh run_batch
set_field "$T/run_batch/config.json" "j['train']['batchSize']=4294967297"
expect_error "config.json batchSize 4294967297" "batchSize" train --out "$T/run_batch" --resume --iterations 4
fresh run_trunc
optim="$T/run_trunc/checkpoints/2/optim.pt"
head -c 1000 "$optim" > "$optim.new" && rm "$optim" && mv "$optim.new" "$optim"
expect_error "truncated optimizer state" "optim.pt" train --out "$T/run_trunc" --resume --iterations 4

# 3. A full disk.
features="$T/world/features/sem.hdf5"
sum=$(md5sum < "$features")
expect_error "features build, full disk, over a good file" "disk full" \
  full_disk 64 "$W" features build --data "$T/world" --kind semantic --seed 5 --out "$features"
if [ "$(md5sum < "$features")" = "$sum" ] && no_tmp_left "$T/world/features"; then
  row "  the good feature file" "unchanged, no temporary left" ok
else
  row "  the good feature file" "changed or a temporary left" FAIL
fi
expect_error "train, full disk" "disk full" full_disk 64 bash -c 'train --iterations 2 --out "$T/run_full"'
if [ -d "$T/run_full" ] && no_tmp_left "$T/run_full"; then row "  the run folder" "no temporary left" ok; else row "  the run folder" "a temporary left" FAIL; fi
"$W" agent run --agent shortest --data "$T/world" --split train --out "$T/preds.json" >/dev/null 2>&1 &&
  "$W" eval --data "$T/world" --split train --preds "$T/preds.json" --per-episode "$T/ep_full.jsonl" >/dev/null 2>&1 ||
  { echo "agent run or eval failed"; exit 1; }
kib=$(( $(stat -c %s "$T/ep_full.jsonl") / 2048 ))
[ "$kib" -ge 1 ] || { echo "per-episode output too small to cut in half: $(stat -c %s "$T/ep_full.jsonl") bytes"; exit 1; }
mkdir -p "$T/eval_out"
expect_error "eval --per-episode, full disk" "disk full" \
  full_disk "$kib" "$W" eval --data "$T/world" --split train --preds "$T/preds.json" --per-episode "$T/eval_out/ep.jsonl"
if [ ! -e "$T/eval_out/ep.jsonl" ] && no_tmp_left "$T/eval_out"; then
  row "  its output" "not written, no temporary left" ok
else
  row "  its output" "cut output or a temporary left" FAIL
fi
expect_error "world generate, full disk" "disk full" full_disk 8 "$W" world generate --out "$T/world_full" --houses 4 --seed 2
if no_tmp_left "$T/world_full" && python3 - "$T/world_full" <<'PY'
import json, pathlib, sys
for f in pathlib.Path(sys.argv[1]).rglob("*.json"):
    json.load(open(f))  # every file left is whole
PY
then row "  the world folder" "every file left whole, no temporary left" ok
else row "  the world folder" "a truncated file or a temporary left" FAIL; fi

# 4. Outputs that are inputs; a world over a world.
expect_error "agent run --out the split" "an input of this command" "$W" agent run --agent shortest --data "$T/world" --split train --out "$T/world/R2R/R2R_train.json"
connectivity=$(ls "$T/world/connectivity/"*_connectivity.json | head -n 1)
expect_error "agent run --out a connectivity file" "dataset's inputs" "$W" agent run --agent shortest --data "$T/world" --split train --out "$connectivity"
expect_error "eval --per-episode the predictions" "an input of this command" "$W" eval --data "$T/world" --split train --preds "$T/preds.json" --per-episode "$T/preds.json"
expect_error "eval --per-episode the split" "an input of this command" "$W" eval --data "$T/world" --split train --preds "$T/preds.json" --per-episode "$T/world/R2R/R2R_train.json"
expect_error "world generate into a world" "give --force" "$W" world generate --out "$T/world" --houses 3 --seed 3
cp -r "$T/world" "$T/world_again"
if "$W" world generate --out "$T/world_again" --houses 3 --seed 3 --force >/dev/null 2>&1 &&
   [ "$(ls "$T/world_again/connectivity/" | grep -c _connectivity.json)" -eq 3 ] && [ ! -e "$T/world_again/features" ]; then
  row "world generate --force into a world" "cleared: 3 scans, no old features" ok
else
  row "world generate --force into a world" "old scans or features left" FAIL
fi

# 5. Endless inputs; a damaged file the library itself crashes on.
expect_error "eval --preds /dev/zero" "more than 1073741824" "$W" eval --data "$D" --split val_seen --preds /dev/zero
expect_error "features info, a file libhdf5 segfaults on" "damaged HDF5 file" \
  "$W" features info "$2/tests/data/bad/features/stab_iterate_segv_1.hdf5"

# 6. The same build twice gives the same bytes.
"$W" features build --data "$T/world" --kind semantic --seed 4 --out "$T/again.hdf5" >/dev/null 2>&1
sleep 1
"$W" features build --data "$T/world" --kind semantic --seed 4 --out "$T/again2.hdf5" >/dev/null 2>&1
if cmp -s "$T/again.hdf5" "$T/again2.hdf5"; then row "features build twice" "identical bytes" ok; else row "features build twice" "files differ" FAIL; fi

echo "hostile cases: $failures failed"
[ "$failures" -eq 0 ]
