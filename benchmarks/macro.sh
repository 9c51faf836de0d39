#!/usr/bin/env bash
# Macro benchmarks: whole missions through the memsgins CLI.
#
# For each mission of benchmarks/scenarios/ it simulates the data into a scratch folder
# (never inside the repository unless --scratch says so), then times, one after the other:
#
#   simulate       memsgins simulate SCENARIO --out DATA           (generation, written to disk)
#   filter         memsgins filter DATA/config.yaml                (forward KF, with all I/O)
#   filter --rts   memsgins filter DATA/config.yaml --rts          (KF + RTS)
#   smooth         memsgins smooth DATA/config.yaml                (KF + RTS + factor graph, std)
#   smooth no-std  the same with smoother.compute_covariance: false
#   compare        memsgins compare DATA/config.yaml               (all three, report, figures)
#
# Each command runs under /usr/bin/time (GNU time: wall s, user s, sys s, peak RSS KiB) and
# `timeout`; the 1-min load average is read from /proc/loadavg before and after it. The table
# (markdown) goes to stdout and is appended to benchmarks/results/macro_<date>.md.
#
# Usage: benchmarks/macro.sh [options] [MISSION...]
#   MISSION          10min 1h 4h 10h, or all (default: 10min 1h; 4h and 10h take long);
#                    1h_1khz: the 1 h drive with a 1 kHz IMU (not in all)
#   --bin PATH       the memsgins executable (default: $MEMSGINS_BIN, else build/memsgins)
#   --scratch DIR    data and outputs (default: ${TMPDIR:-/tmp}/memsgins_macro)
#   --steps LIST     comma-separated subset of simulate,filter,rts,smooth,smooth_nostd,compare
#   --reuse          keep existing simulated data (skip 'simulate' when DATA/config.yaml exists)
#   --clean          delete each mission's scratch data after it is measured
#   --clean-only     delete the whole scratch folder and exit
#   --timeout S      per-command limit in seconds (default 900)
#   --max-mem MIB    per-command address-space limit (ulimit -v, default 85% of MemAvailable);
#                    a step whose peak, extrapolated from a shorter mission, exceeds it is skipped
#   --results FILE   append the table here (default benchmarks/results/macro_<date>.md);
#                    --no-results: stdout only
#   --no-truth       run every estimator step on a copy of the configuration without the truth
#                    files (config_notruth.yaml): the job as a user runs it, no scoring, and for
#                    `smooth` nothing at the IMU rate held in memory (the IMU streamed)
#   --sim-bench PATH also run sim_bench for the 1 h generation in memory and the 1 kHz
#                    round trip (BM_SimulateOneHour, BM_RoundTrip30Min/1000)
#   -h, --help
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
command_line="benchmarks/macro.sh $*"
scenario_dir="$repo/benchmarks/scenarios"

bin="${MEMSGINS_BIN:-$repo/build/memsgins}"
scratch="${TMPDIR:-/tmp}/memsgins_macro"
steps="simulate,filter,rts,smooth,smooth_nostd,compare"
reuse=0
no_truth=0
clean=0
clean_only=0
timeout_s=900
max_mem_mib=""
results="$repo/benchmarks/results/macro_$(date +%Y-%m-%d).md"
sim_bench=""
missions=()

usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "macro.sh: $*" >&2; exit 2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --scratch) scratch="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --reuse) reuse=1; shift ;;
    --clean) clean=1; shift ;;
    --clean-only) clean_only=1; shift ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --max-mem) max_mem_mib="$2"; shift 2 ;;
    --results) results="$2"; shift 2 ;;
    --no-results) results=""; shift ;;
    --no-truth) no_truth=1; shift ;;
    --sim-bench) sim_bench="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    all) missions=(10min 1h 4h 10h); shift ;;
    10min|1h|1h_1khz|4h|10h) missions+=("$1"); shift ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
[[ ${#missions[@]} -gt 0 ]] || missions=(10min 1h)

# The scratch folder holds only what this script makes; refuse anything that looks like a
# system or home folder before deleting.
safe_rm() {
  local d="$1"
  [[ -n "$d" && "$d" != "/" && "$d" != "$HOME" && "$d" != "$repo" && -d "$d" ]] || return 0
  rm -rf -- "$d"
}
if [[ $clean_only -eq 1 ]]; then
  safe_rm "$scratch"
  echo "removed $scratch"
  exit 0
fi

[[ -x "$bin" ]] || die "no memsgins executable at '$bin' (build it, or pass --bin PATH)"
[[ "$timeout_s" =~ ^[0-9]+$ ]] || die "--timeout expects whole seconds"
command -v timeout >/dev/null || die "'timeout' (coreutils) is required"

# GNU time gives wall, CPU and peak RSS of the command and its children. Without it (Debian
# package 'time'), fall back to bash's own timing and poll VmHWM of the process while it runs.
have_gnu_time=0
if [[ -z "${MACRO_NO_GNU_TIME:-}" && -x /usr/bin/time ]] &&
  /usr/bin/time -f '%e' -o /dev/null true 2>/dev/null; then
  have_gnu_time=1
fi

mem_available_mib() { awk '/^MemAvailable:/ {print int($2 / 1024)}' /proc/meminfo; }
if [[ -z "$max_mem_mib" ]]; then max_mem_mib=$(( $(mem_available_mib) * 85 / 100 )); fi
[[ "$max_mem_mib" =~ ^[0-9]+$ ]] || die "--max-mem expects MiB"

load1() { cut -d' ' -f1 /proc/loadavg; }

# run_timed LOG CMD... : runs CMD with the limits, prints "rc wall user sys maxrss_kib".
run_timed() {
  local log="$1"; shift
  local tf; tf="$(mktemp)"
  local rc=0
  if [[ $have_gnu_time -eq 1 ]]; then
    ( ulimit -v $(( (max_mem_mib + 1024) * 1024 ))
      exec /usr/bin/time -f '%e %U %S %M' -o "$tf" timeout "$timeout_s" "$@" ) >"$log" 2>&1 || rc=$?
    local t; t="$(tail -n 1 "$tf")"
    # GNU time prefixes "Command exited with non-zero status N" on a failure.
    echo "$rc $t"
  else
    local TIMEFORMAT='%R %U %S'
    local hwm=0 pid p h
    { time {
        ( ulimit -v $(( (max_mem_mib + 1024) * 1024 ))
          exec timeout "$timeout_s" "$@" ) >"$log" 2>&1 &
        pid=$!
        # timeout forks the command: read the high-water mark of both while they run.
        while kill -0 "$pid" 2>/dev/null; do
          for p in "$pid" $(pgrep -P "$pid" 2>/dev/null || true); do
            h=$(awk '/^VmHWM:/ {print $2}' "/proc/$p/status" 2>/dev/null || true)
            if [[ -n "$h" ]] && (( h > hwm )); then hwm=$h; fi
          done
          sleep 0.1
        done
        wait "$pid" || rc=$?
      }; } 2>"$tf"
    echo "$rc $(tail -n 1 "$tf") $hwm"
  fi
  rm -f "$tf"
}

mission_label() {
  case "$1" in 10min) echo "10 min" ;; 1h) echo "1 h" ;; 1h_1khz) echo "1 h, 1 kHz" ;; 4h) echo "4 h" ;; 10h) echo "10 h" ;; esac
}

# Extrapolated peak (MiB) of STEP for a mission of RECORDS IMU records, from the largest
# shorter mission measured in this run: linear in the records. Empty when nothing to go on.
declare -A peak_mib_of=() records_of_step=()
predict_peak() {
  local step="$1" records="$2"
  [[ -n "${peak_mib_of[$step]:-}" ]] || return 0
  awk -v p="${peak_mib_of[$step]}" -v r0="${records_of_step[$step]}" -v r="$records" \
    'BEGIN { printf "%d", p * r / r0 }'
}

# The configuration the estimator steps run: the simulated one, or (--no-truth) a copy
# without its truth files.
config_of() {  # data_dir
  if [[ $no_truth -eq 0 ]]; then echo "$1/config.yaml"; return; fi
  grep -v '^ *truth_\(nav\|imu_errors\)_path:' "$1/config.yaml" >"$1/config_notruth.yaml"
  echo "$1/config_notruth.yaml"
}

rows=()
add_row() { rows+=("$1"); echo "$1"; }

# Where the time goes inside one command, from its summary.json / comparison.json: the
# pipeline's own wall clock for the whole job and per estimator, and the smoother's stages.
stage_rows=()
have_python=0
command -v python3 >/dev/null && have_python=1
stage_row() {  # label est dir
  [[ $have_python -eq 1 ]] || return 0
  local f="$3/summary.json"
  [[ -f "$f" ]] || f="$3/comparison.json"
  [[ -f "$f" ]] || return 0
  local r
  r="$(python3 - "$f" <<'PY' 2>/dev/null || true
import json, sys
d = json.load(open(sys.argv[1]))
e = d.get("estimators", {})
def s(k):
    v = e.get(k, {}).get("seconds")
    return "-" if v is None else "%.2f" % v
fg = e.get("fg", {}).get("solver", {})
split = "-"
if fg:
    split = "%.2f / %.2f / %.2f / %.2f" % tuple(fg.get(k, float("nan")) for k in
        ("preintegration_s", "solve_s", "covariance_s", "output_s"))
it = fg.get("iterations", "-") if fg else "-"
print("%.2f | %s | %s | %s | %s | %s" % (d.get("total_seconds", float("nan")), s("kf"), s("rts"),
      s("fg"), split, it))
PY
)"
  [[ -n "$r" ]] && stage_rows+=("| $1 | $2 | $r |")
  return 0
}

header="| mission | IMU records | estimator | wall s | CPU s (user+sys) | peak MiB | load 1-min before/after | note |"
sep="|---|---:|---|---:|---:|---:|---|---|"

start_date="$(date '+%Y-%m-%d %H:%M %Z')"
echo "memsgins macro benchmarks, $start_date, $(nproc) cores, $(awk '/^MemTotal:/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo) RAM"
echo "binary: $bin; scratch: $scratch; timeout ${timeout_s} s; memory limit ${max_mem_mib} MiB$( [[ $no_truth -eq 1 ]] && echo "; configurations without the truth files (--no-truth)")"
[[ $have_gnu_time -eq 1 ]] || echo "note: /usr/bin/time missing (Debian package 'time'): bash timing, peak RSS by polling VmHWM"
echo
echo "$header"
echo "$sep"

mkdir -p "$scratch"
for m in "${missions[@]}"; do
  scenario="$scenario_dir/drive_$m.yaml"
  [[ -f "$scenario" ]] || die "no scenario $scenario"
  data="$scratch/$m"
  label="$(mission_label "$m")"
  records="?"

  for step in ${steps//,/ }; do
    case "$step" in
      simulate)
        if [[ $reuse -eq 1 && -f "$data/config.yaml" ]]; then continue; fi
        safe_rm "$data"
        cmd=("$bin" simulate "$scenario" --out "$data"); est="simulate (write data)" ;;
      filter) cmd=("$bin" filter "$(config_of "$data")" --out "$data/out_filter"); est="KF" ;;
      rts) cmd=("$bin" filter "$(config_of "$data")" --rts --out "$data/out_rts"); est="KF + RTS" ;;
      smooth) cmd=("$bin" smooth "$(config_of "$data")" --out "$data/out_smooth"); est="smoother (KF + RTS + FG, std)" ;;
      smooth_nostd)
        [[ -f "$data/config.yaml" ]] || die "no $data/config.yaml (run the simulate step)"
        base="$(config_of "$data")"
        sed 's/^\( *compute_covariance:\).*/\1 false/' "$base" >"${base%.yaml}_nostd.yaml"
        grep -q 'compute_covariance: false' "${base%.yaml}_nostd.yaml" ||
          die "could not switch off smoother.compute_covariance in $base"
        cmd=("$bin" smooth "${base%.yaml}_nostd.yaml" --out "$data/out_smooth_nostd"); est="smoother, no std" ;;
      compare) cmd=("$bin" compare "$(config_of "$data")" --out "$data/out_compare"); est="compare (KF, RTS, FG, report)" ;;
      *) die "unknown step '$step'" ;;
    esac
    if [[ "$step" != simulate && ! -f "$data/config.yaml" ]]; then
      die "no $data/config.yaml: run with the simulate step first"
    fi
    if [[ "$records" == "?" && -f "$data/imu.txt" ]]; then
      records=$(grep -vc '^[#%]' "$data/imu.txt" || true)
    fi
    note=""
    if [[ "$step" != simulate && "$records" != "?" ]]; then
      pred="$(predict_peak "$step" "$records")"
      if [[ -n "$pred" && "$pred" -gt "$max_mem_mib" ]]; then
        add_row "| $label | $records | $est | - | - | - | - | skipped: peak extrapolated from ${records_of_step[$step]} records is $pred MiB > limit $max_mem_mib MiB |"
        continue
      fi
    fi
    mkdir -p "$scratch/logs"
    log="$scratch/logs/${m}_${step}.log"
    l0="$(load1)"
    read -r rc wall user sys kib < <(run_timed "$log" "${cmd[@]}")
    l1="$(load1)"
    if [[ "$step" == simulate && -f "$data/imu.txt" ]]; then
      records=$(grep -vc '^[#%]' "$data/imu.txt" || true)
    fi
    cpu="$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')"
    mib="$(awk -v k="$kib" 'BEGIN { printf "%.0f", k / 1024 }')"
    case "$rc" in
      0) note="" ;;
      124) note="timed out after ${timeout_s} s" ;;
      *) note="exit $rc: $(grep -m1 -i 'error' "$log" | cut -c1-120 || true)" ;;
    esac
    if [[ "$rc" == 0 && "$step" != simulate && "$records" != "?" ]]; then
      peak_mib_of[$step]="$mib"; records_of_step[$step]="$records"
    fi
    add_row "| $label | $records | $est | $wall | $cpu | $mib | $l0 / $l1 | $note |"
    if [[ "$rc" == 0 && "$step" != simulate ]]; then stage_row "$label" "$est" "${cmd[${#cmd[@]}-1]}"; fi
  done
  if [[ $clean -eq 1 ]]; then safe_rm "$data"; fi
done

stage_header="| mission | estimator | job s | KF s | RTS s | FG s | FG preint / solve / cov / output s | FG iterations |"
stage_sep="|---|---|---:|---:|---:|---:|---|---:|"
if [[ ${#stage_rows[@]} -gt 0 ]]; then
  echo
  echo "Inside the commands (the pipeline's wall clock, from summary.json / comparison.json):"
  echo
  echo "$stage_header"
  echo "$stage_sep"
  printf '%s\n' "${stage_rows[@]}"
fi

bench_lines=()
if [[ -n "$sim_bench" ]]; then
  [[ -x "$sim_bench" ]] || die "no sim_bench at '$sim_bench'"
  l0="$(load1)"
  out="$("$sim_bench" --benchmark_filter='BM_SimulateOneHour|BM_RoundTrip30Min/1000' 2>/dev/null)"
  l1="$(load1)"
  echo
  echo "sim_bench (load $l0 / $l1):"
  echo '```'
  echo "$out" | grep -E '^(BM_|-|Benchmark)'
  echo '```'
  bench_lines=("" "sim_bench --benchmark_filter='BM_SimulateOneHour|BM_RoundTrip30Min/1000' (load 1-min $l0 / $l1):" '```')
  while IFS= read -r line; do bench_lines+=("$line"); done < <(echo "$out" | grep -E '^(BM_|-|Benchmark)')
  bench_lines+=('```')
fi

if [[ -n "$results" ]]; then
  mkdir -p "$(dirname "$results")"
  {
    [[ -s "$results" ]] || echo "# memsgins macro benchmarks, $(date +%Y-%m-%d)"
    echo
    echo "## Run of $start_date"
    echo
    echo "Machine: $(lscpu | awk -F: '/^Model name/ {gsub(/^ +/, "", $2); print $2}'), $(nproc) cores," \
         "$(awk '/^MemTotal:/ {printf "%.1f GiB", $2 / 1048576}' /proc/meminfo) RAM;" \
         "$(. /etc/os-release && echo "$PRETTY_NAME"); binary ${bin#"$repo"/}."
    echo "Command: \`$command_line\` (missions ${missions[*]}; steps $steps; timeout ${timeout_s} s; limit ${max_mem_mib} MiB)."
    echo "Wall and CPU time and peak RSS from $([[ $have_gnu_time -eq 1 ]] && echo "GNU time (/usr/bin/time -f '%e %U %S %M')" || echo "bash time and polled VmHWM");"
    echo "the load average is the machine's 1-min figure before and after each command."
    echo
    echo "$header"
    echo "$sep"
    printf '%s\n' "${rows[@]}"
    if [[ ${#stage_rows[@]} -gt 0 ]]; then
      echo
      echo "Inside the commands (the pipeline's own wall clock, from summary.json / comparison.json):"
      echo
      echo "$stage_header"
      echo "$stage_sep"
      printf '%s\n' "${stage_rows[@]}"
    fi
    [[ ${#bench_lines[@]} -eq 0 ]] || printf '%s\n' "${bench_lines[@]}"
  } >>"$results"
  echo
  echo "appended to $results"
fi
