#!/usr/bin/env bash
# Installs what is needed, builds the release preset and runs the whole test suite; then the
# sanitizer build (preset `sanitize`: clang, ASan + UBSan) runs every test that needs no
# LibTorch again (a test whose only fault is LeakSanitizer's own tracer crashing at exit, a
# known intermittent fault of the runtime, runs once more: scripts/lsan_tracer_only.sh), and a
# short run of every parser's fuzzer (scripts/fuzz.sh, 15 s each). Tests
# that need ../shared/data skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
ctest --preset release -j2 "$@"
bash scripts/build.sh sanitize
# One rerun of the tests that failed only because LeakSanitizer's tracer crashed after they
# passed (google/sanitizers#1353, intermittent); any other failure fails here.
if ! ctest --preset sanitize -j2 "$@"; then
  bash scripts/lsan_tracer_only.sh build/sanitize/Testing/Temporary
  echo "test.sh: rerunning the tests whose only fault was LeakSanitizer's tracer crash"
  ctest --preset sanitize --rerun-failed "$@"
fi
bash scripts/fuzz.sh 15
