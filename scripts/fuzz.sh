#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/*_fuzz.cc) with clang into build/fuzz and runs each for a
# bounded time: ./scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   (default 30 s, all targets)
# JOBS targets run at a time (default: the number of cores), so the run takes about
# ceil(targets / JOBS) * SECONDS wall. clang, its libFuzzer and sanitizer runtimes
# (libclang-rt-14-dev on Debian 12) and llvm-symbolizer are installed first
# (scripts/install-deps.sh --fuzz).
#
# The build is fuzz/CMakeLists.txt: the layers the readers live in (math, earth, imu, ins, io,
# sim; not the estimators) compiled with coverage instrumentation and ASan+UBSan
# (-fsanitize=fuzzer-no-link,address,undefined), so the fuzzer sees inside the readers, not
# only the harness; -O2, with line tables only (-gline-tables-only) for the reports. Each
# target starts from the committed seeds in fuzz/corpus/<target>/ (read only) and grows its
# own working corpus in build/fuzz/corpus/<target>/; dictionaries of the YAML keys and file
# tokens are made from the sources. A crash, a sanitizer report, an exception other than
# memsgins::Error, a timeout (> 10 s on one input) or running out of memory (> 2 GB) is a
# finding: the input is saved as build/fuzz/artifacts/<target>/crash-*, and the script exits 1
# after running every target. Reproduce one with: build/fuzz/<target> <artifact file>
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
shift || true
jobs="${JOBS:-$(nproc)}"
build=build/fuzz
./scripts/install-deps.sh --fuzz
# Symbolised stack traces in the reports: Debian installs the symbolizer under a versioned name.
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && ! command -v llvm-symbolizer >/dev/null; then
  for s in /usr/lib/llvm-*/bin/llvm-symbolizer; do
    [ -x "$s" ] && export ASAN_SYMBOLIZER_PATH="$s"
  done
fi

if [ "$#" -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in fuzz/*_fuzz.cc; do targets+=("$(basename "$f" .cc)"); done
fi

flags="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
# A build folder configured from another source folder (the root, before fuzz/CMakeLists.txt)
# is reconfigured from scratch; its objects are rebuilt anyway.
if [ -f "$build/CMakeCache.txt" ] &&
    ! grep -q "^CMAKE_HOME_DIRECTORY:INTERNAL=$(pwd)/fuzz\$" "$build/CMakeCache.txt"; then
  rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
fi
CC=clang CXX=clang++ cmake -S fuzz -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$flags" >/dev/null
t_build=$SECONDS
cmake --build "$build" --target "${targets[@]}" -j"$jobs"
echo "fuzz: build took $((SECONDS - t_build)) s"

# Dictionaries: the quoted words of the configuration and scenario readers, and the tokens
# the text readers treat specially.
mkdir -p "$build/dict"
{
  grep -oh '"[a-z_][a-z0-9_]*"' src/io/config.cc src/io/config_reader.cc | sort -u
  printf '"%s"\n' ": " "\\x0a  " "\\x0a    " "[" "]" "{" "}" ", " ".inf" "-.inf" ".nan" "~" \
    "true" "false" "- " "[[1, 0, 0], [0, 1, 0], [0, 0, 1]]" "&a " "*a" "!!str " "? "
} >"$build/dict/config_fuzz.dict"
{
  grep -oh '"[a-z_][a-z0-9_]*"' src/sim/*.cc | sort -u
  printf '"%s"\n' ": " "\\x0a  " "\\x0a    " "[" "]" "{" "}" ", " ".inf" "-.inf" ".nan" "- " \
    "1e9" "-1" "0"
} >"$build/dict/scenario_fuzz.dict"
printf '"%s"\n' "nan" "inf" "-inf" "1e308" "1e999" "4.9e-324" "," " " "\\x09" "\\x0d\\x0a" \
  "\\x0a" "#" "%" "604800" "604799.99" "-" "+" "e-" "E+" "0x1p3" "\\xef\\xbb\\xbf" \
  >"$build/dict/text.dict"
{
  cat "$build/dict/text.dict"
  grep -oh '"[A-Za-z%(][^"\\ ]\{0,20\}"' src/io/rtklib_pos.cc | sort -u
  printf '"%s"\n' "2023/03/01 " "00:00:00.000" " 1 " " 5 " "x-ecef(m)" "sdxy(m)"
} >"$build/dict/rtklib_pos_fuzz.dict"
{
  cat "$build/dict/text.dict"
  grep -oh '"[A-Za-z_(][^"\\ ]\{0,20\}"' src/io/gnss_ins_sim.cc | grep -v '\.h"$' | sort -u
  printf '"%s"\n' "\\x1e" "time (sec)" "gyro_x (deg/s)" "gyro_y (rad/s)" "accel_z (m/s^2)" \
    "gps_time (sec)" "gps_lat (deg)" "gps_alt (m)" "gps_vN (m/s)" "ref_pos_lat (deg)" \
    "ref_vel_x (m/s)" "ref_Yaw (deg)" "ref_Roll (rad)" "gps_visibility" "1.0" "0.0" ","
} >"$build/dict/gnss_ins_sim_fuzz.dict"
{
  cat "$build/dict/text.dict"
  printf '"%s"\n' "command type" "ini lat (deg)" "vx_body (m/s)" "command duration (s)" \
    "GPS visibility" "\\x0a1," "\\x0a2," "\\x0a3," "\\x0a4," "\\x0a5," "\\x0a6," "90" "-180" "360" \
    "1e6" "0.001"
} >"$build/dict/motion_csv_fuzz.dict"
dict_for() {
  if [ -f "$build/dict/$1.dict" ]; then echo "$build/dict/$1.dict"; else echo "$build/dict/text.dict"; fi
}

# One target: its log in build/fuzz/<target>.log and its status (0: no finding) in
# build/fuzz/<target>.status.
fuzz_one() {
  local t=$1 corpus="$build/corpus/$1" artifacts="$build/artifacts/$1" seeds=() rc=0
  mkdir -p "$corpus" "$artifacts"
  [ -d "fuzz/corpus/$t" ] && seeds=("fuzz/corpus/$t")
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" \
    UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}" \
    "$build/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
      -print_final_stats=1 -dict="$(dict_for "$t")" -artifact_prefix="$artifacts/" \
      "$corpus" "${seeds[@]}" >"$build/$t.log" 2>&1 || rc=$?
  echo "$rc" >"$build/$t.status"
}

echo "fuzz: ${#targets[@]} targets, ${seconds} s each, ${jobs} at a time"
running=0
for t in "${targets[@]}"; do
  rm -f "$build/$t.status"
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  fuzz_one "$t" &
  running=$((running + 1))
done
wait || true

failed=()
for t in "${targets[@]}"; do
  rc=$(cat "$build/$t.status" 2>/dev/null || echo "no status")
  if [ "$rc" != 0 ]; then
    failed+=("$t")
    echo "=== $t: FINDING (exit $rc; log: $build/$t.log, inputs: $build/artifacts/$t/):"
    grep -E "ERROR|FINDING|runtime error|Test unit written|SUMMARY" "$build/$t.log" | head -20 || true
  else
    echo "=== $t: $(grep -E "stat::number_of_executed_units" "$build/$t.log" | awk '{print $2}') runs," \
      "$(grep -oE "cov: [0-9]+" "$build/$t.log" | tail -1)," \
      "corpus $(find "$build/corpus/$t" -type f | wc -l) inputs"
  fi
done

if [ "${#failed[@]}" -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]}"
  exit 1
fi
echo "fuzz: no findings in ${#targets[@]} targets (${seconds} s each)"
