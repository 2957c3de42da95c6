#!/usr/bin/env bash
# Installs what is needed, builds the release preset and runs the whole test suite. Tests that
# need ../shared/data skip with a message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
ctest --preset release -j2 "$@"
