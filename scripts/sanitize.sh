#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DMEMSGINS_SANITIZE=ON; the test executables and the `memsgins` binary test_cli runs, no
# benchmarks) into build/sanitize and runs ctest there. -O2 keeps the suite fast enough for
# CI on two cores; -g1 (function names and line tables, enough for the reports' stack traces)
# instead of -g compiles the Eigen-heavy estimators in 2/3 of the time and half the memory
# (src/filter/kf.cc: 258 s and 4.0 GB instead of 386 s and 7.1 GB). Any sanitizer report
# fails its test: UBSan is built with -fno-sanitize-recover, ASan aborts on the first error,
# LeakSanitizer reports leaks at exit. test_cli runs the sanitized `memsgins` binary, so the
# CLI is checked too.
#   ./scripts/sanitize.sh [extra ctest arguments, e.g. -R test_io]
# SANITIZE_EXCLUDE (a ctest -E regex) skips tests; empty by default.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/sanitize
jobs="${JOBS:-$(nproc)}"
./scripts/install-deps.sh --sanitize
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMEMSGINS_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DMEMSGINS_BUILD_TESTS=ON -DMEMSGINS_BUILD_BENCHMARKS=OFF -DMEMSGINS_FUZZ=OFF >/dev/null
t_build=$SECONDS
cmake --build "$build" -j"$jobs"
echo "sanitize: build took $((SECONDS - t_build)) s"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
exclude=()
[ -n "${SANITIZE_EXCLUDE:-}" ] && exclude=(-E "$SANITIZE_EXCLUDE")
ctest --test-dir "$build" --output-on-failure -j"$jobs" "${exclude[@]}" "$@"
