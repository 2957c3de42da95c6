#!/usr/bin/env bash
# Usage: scripts/lsan_tracer_only.sh TESTING_TEMPORARY_DIR
# Exits 0 when every test that the last ctest run in that directory (its LastTestsFailed.log and
# LastTest.log) counts as failed failed only because LeakSanitizer's own stop-the-world tracer
# crashed at exit: its output holds "Tracer caught signal" and "LeakSanitizer has encountered a
# fatal error", Google Test's "[  PASSED  ]" line, and no sanitizer report (no leak, no ASan error,
# no UBSan runtime error). That crash is a known intermittent fault of the sanitizer runtime
# (google/sanitizers#1353), not of the code under test. Exits 1, naming the test, for any other
# failure, and 2 when the logs are missing.
set -euo pipefail
dir="${1:?usage: scripts/lsan_tracer_only.sh TESTING_TEMPORARY_DIR}"
failed="$dir/LastTestsFailed.log" log="$dir/LastTest.log"
for f in "$failed" "$log"; do
  [ -s "$f" ] || { echo "lsan_tracer_only.sh: $f is missing or empty" >&2; exit 2; }
done
status=0
while IFS= read -r line; do
  name="${line#*:}"
  [ -n "$name" ] || continue
  # The test's section of LastTest.log: from its "N/M Testing: NAME" line to its end-time line.
  section="$(awk -v n="$name" '
    $0 ~ /^[0-9]+\/[0-9]+ Testing: / { inside = (substr($0, index($0, "Testing: ") + 9) == n) }
    inside { print }
    inside && index($0, "\"" n "\" end time:") == 1 { inside = 0 }' "$log")"
  if [ -z "$section" ]; then
    echo "lsan_tracer_only.sh: $name failed and $log has no output of it" >&2; status=1; continue
  fi
  if grep -q "Tracer caught signal" <<<"$section" &&
     grep -q "LeakSanitizer has encountered a fatal error" <<<"$section" &&
     grep -qF "[  PASSED  ]" <<<"$section" &&
     ! grep -qE "ERROR: (LeakSanitizer: detected|AddressSanitizer)|runtime error:|\[  FAILED  \]" <<<"$section"; then
    echo "lsan_tracer_only.sh: $name passed, then LeakSanitizer's tracer crashed at exit"
  else
    echo "lsan_tracer_only.sh: $name failed for a reason other than LeakSanitizer's tracer crash" >&2
    status=1
  fi
done < "$failed"
exit "$status"
