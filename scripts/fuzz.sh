#!/usr/bin/env bash
# Builds the libFuzzer harnesses (preset `sanitize`: clang, ASan + UBSan) and runs each parser's
# for SECONDS (default 300 locally; scripts/test.sh runs 15 in CI) on its seed corpus from
# tests/data and tests/fuzz/seeds. Prints executions per target; exits non-zero when any
# target crashed, leaked or hung (the input is saved under build/sanitize/findings/).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET ...]; FUZZ_RUNS=N also stops each target after N
# executions (e.g. FUZZ_RUNS=1000000 scripts/fuzz.sh 36000 for 10^6 per parser).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-300}"
runs_limit="${FUZZ_RUNS:--1}"
shift || true
bash scripts/setup.sh >/dev/null
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize --target winnav_fuzzers >/dev/null
d=tests/data
s=tests/fuzz/seeds
declare -A seeds=(
  [connectivity]="$d/good/connectivity $d/bad/connectivity"
  [r2r]="$d/good/R2R $d/bad/R2R"
  [reverie]="$d/good/REVERIE $d/bad/REVERIE"
  [bbox]="$d/good/REVERIE/BBox $d/bad/BBox"
  [objpos]="$d/good/REVERIE $d/bad/objpos"
  [roomlabels]="$d/good/regions $d/bad/regions"
  [submission]="$s/submission"
  [tsv]="$s/tsv $d/bad/features"
  [hdf5]="$s/hdf5 $d/bad/features"
  [tokenizer]="$s/tokenizer"
  [json]="$d/good/R2R $d/good/regions $d/bad/connectivity"
)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(connectivity r2r reverie bbox objpos roomlabels submission tsv hdf5 tokenizer json)
out=build/sanitize/findings
mkdir -p "$out"
failed=0
printf '%-14s %12s %8s %10s  %s\n' target executions seconds "exec/s" result
for t in "${targets[@]}"; do
  corpus="build/sanitize/corpus/$t"
  mkdir -p "$corpus"
  log="build/sanitize/$t.log"
  # shellcheck disable=SC2086
  # Leaks inside libhdf5 on malformed files are the library's own (no winnav frame), suppressed.
  # An impossible allocation returns null, as glibc's malloc does (libhdf5 then reports an
  # error), instead of ASan's abort; asan.supp says which libhdf5 reports are not winnav's.
  # No fuzz input is near 64 MiB, so a larger allocation is a damaged size: refused at once
  # (ASan would first poison its shadow, seconds per input); a 32 MiB quarantine halves RSS.
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:max_allocation_size_mb=64:quarantine_size_mb=32:suppressions=tests/fuzz/asan.supp UBSAN_OPTIONS=halt_on_error=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp \
     "build/sanitize/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -runs="$runs_limit" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$out/$t-" -print_final_stats=1 "$corpus" ${seeds[$t]} > "$log" 2>&1; then
    result=ok
  else
    result="FAILED (see $log and $out/$t-*)"
    failed=1
  fi
  runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
  secs=$(grep -oE 'Done [0-9]+ runs in [0-9]+ second' "$log" | grep -oE 'in [0-9]+' | grep -oE '[0-9]+' || echo "$seconds")
  printf '%-14s %12s %8s %10s  %s\n' "$t" "$runs" "$secs" "$(( runs / (secs > 0 ? secs : 1) ))" "$result"
done
exit $failed
