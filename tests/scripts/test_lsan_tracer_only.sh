#!/usr/bin/env bash
# scripts/lsan_tracer_only.sh on the logs of a real ctest run: a tiny CMake project whose tests
# print what a sanitizer run prints. Only a run whose every failure is a passed test followed by
# LeakSanitizer's tracer crash may be rerun; a leak report, a failed assertion or a missing log
# may not. Usage: test_lsan_tracer_only.sh SOURCE_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
CHECK="$1/scripts/lsan_tracer_only.sh"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
passed='echo "[  PASSED  ] 1 test."'
tracer='echo "Tracer caught signal 11: addr=0x3ad8 pc=0x1 sp=0x2"; echo "==7==LeakSanitizer has encountered a fatal error."; exit 1'
# project NAME=COMMAND...: a CMake project with one test per argument, configured and run by ctest.
project() {
  rm -rf "$T/p" && mkdir -p "$T/p"
  { echo 'cmake_minimum_required(VERSION 3.16)'; echo 'project(p NONE)'; echo 'enable_testing()'
    for t in "$@"; do printf 'add_test(NAME %s COMMAND sh -c [=[%s]=])\n' "${t%%=*}" "${t#*=}"; done
  } > "$T/p/CMakeLists.txt"
  cmake -S "$T/p" -B "$T/p/build" > /dev/null
  (cd "$T/p/build" && ctest > /dev/null 2>&1) && { echo "FAIL: the project's tests should fail"; exit 1; }
  return 0
}
verdict() { local rc=0; bash "$CHECK" "$T/p/build/Testing/Temporary" > "$T/out.txt" 2>&1 || rc=$?; echo "$rc"; }

# Two tests that passed and then crashed the tracer, beside one that passed: a rerun is allowed.
project "Ok.One=$passed" "Tracer.A=$passed; $tracer" "Tracer.B=$passed; $tracer"
[ "$(verdict)" = 0 ]
grep -q "Tracer.A passed, then LeakSanitizer's tracer crashed" "$T/out.txt"
grep -q "Tracer.B passed" "$T/out.txt"
# A test whose assertion failed before the crash (Google Test prints "[  PASSED  ] 0 tests."
# then "[  FAILED  ]"): no rerun, and it is named.
project "Tracer.A=$passed; $tracer" "Broken.Assert=echo \"[  PASSED  ] 0 tests.\"; echo \"[  FAILED  ] 1 test\"; $tracer"
[ "$(verdict)" = 1 ]
grep -q "Broken.Assert failed for a reason other than" "$T/out.txt"
# A real leak report, and an ASan error, are failures even with the tracer line beside them.
project "Leak.Report=$passed; echo \"==7==ERROR: LeakSanitizer: detected memory leaks\"; $tracer"
[ "$(verdict)" = 1 ]
project "Asan.Report=$passed; echo \"==7==ERROR: AddressSanitizer: heap-use-after-free\"; $tracer"
[ "$(verdict)" = 1 ]
# A plain non-zero exit, and a test whose name prefixes another's (its own section counts).
project "Plain=exit 3" "Plain.Longer=$passed; $tracer"
[ "$(verdict)" = 1 ]
grep -q "Plain failed for a reason" "$T/out.txt"
grep -q "Plain.Longer passed, then" "$T/out.txt"
# No logs at all.
rm -rf "$T/p/build/Testing"
[ "$(verdict)" = 2 ]
grep -q "LastTestsFailed.log is missing" "$T/out.txt"
echo "lsan_tracer_only.sh: all cases pass"
