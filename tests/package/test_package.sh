#!/usr/bin/env bash
# Installs a built tree into a fresh prefix, builds tests/package/consumer against that prefix
# alone (find_package(winnav)), trains a two-iteration agent on a small procedural world with the
# installed program, and runs the consumer on it. Usage: test_package.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
BUILD="$(cd "$1" && pwd)"
SRC="$(cd "$2" && pwd)"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
P="$T/prefix"
cmake --install "$BUILD" --prefix "$P" > "$T/install.log"
for f in bin/winnav bin/winnav-world bin/winnav-torch include/winnav/sim/BatchEnv.h lib/libwinnav_train.a \
         lib/cmake/winnav/winnavConfig.cmake lib/cmake/winnav/winnavTargets.cmake; do
  [ -e "$P/$f" ] || { echo "FAIL: the install has no $f"; exit 1; }
done
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# Only the prefix: nothing of the source or build tree is on the consumer's paths.
cmake -S "$SRC/tests/package/consumer" -B "$T/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$P" "${launcher[@]}" > "$T/configure.log" 2>&1 ||
  { cat "$T/configure.log"; echo "FAIL: find_package(winnav) against $P"; exit 1; }
cmake --build "$T/consumer" -j2 > "$T/build.log" 2>&1 || { tail -40 "$T/build.log"; echo "FAIL: consumer build"; exit 1; }
if grep -rq -- "$SRC/include" "$T/consumer/compile_commands.json" "$T/consumer/CMakeFiles" 2>/dev/null; then
  echo "FAIL: the consumer was compiled against the source tree's headers"; exit 1
fi

W="$P/bin/winnav"
"$W" world generate --out "$T/world" --houses 4 --seed 2 > "$T/world.log" 2>&1 || { cat "$T/world.log"; false; }
"$W" features build --data "$T/world" --kind semantic --out "$T/world/features/sem.hdf5" > "$T/features.log" 2>&1 ||
  { cat "$T/features.log"; false; }
printf '[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\nthe\n' > "$T/vocab.txt"
"$W" train --data "$T/world" --features sem --agent vlnbert --iterations 2 --validate-every 2 --max-eval 6 \
     --vocab "$T/vocab.txt" --out "$T/agent" > "$T/train.log" 2>&1 || { tail -5 "$T/train.log"; echo "FAIL: train"; exit 1; }
"$T/consumer/consumer" "$T/world" "$T/agent" val_seen | tee "$T/consumer.txt"
grep -q '^loaded [1-9][0-9]* episodes' "$T/consumer.txt"
grep -q '^stepped ' "$T/consumer.txt"
grep -q '^trained agent: [1-9][0-9]* trajectories' "$T/consumer.txt"
# Bad input: winnav's one-line error and a non-zero exit, through the library.
if "$T/consumer/consumer" "$T/world" "$T/nope" val_seen 2> "$T/err.txt"; then
  echo "FAIL: the consumer accepted a missing run folder"; exit 1
fi
grep -q "nope" "$T/err.txt" || { cat "$T/err.txt"; echo "FAIL: the error does not name the run folder"; exit 1; }
echo "package: installed to a prefix, consumer built against it and ran a trained agent"
