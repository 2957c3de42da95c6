#!/usr/bin/env bash
# Installs what is needed, builds the release preset and runs the whole test suite; then the
# sanitizer build (preset `sanitize`: clang, ASan + UBSan) runs every test that needs no
# LibTorch again, and a short run of every parser's fuzzer (scripts/fuzz.sh, 15 s each). Tests
# that need ../shared/data skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
ctest --preset release -j2 "$@"
bash scripts/build.sh sanitize
ctest --preset sanitize -j2 "$@"
bash scripts/fuzz.sh 15
