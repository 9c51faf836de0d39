#!/usr/bin/env bash
# Noise tuning (issue 13, `memsgins tune`) measured on simulated drives. For each preset
# (default, consumer) and seed 1..SEEDS:
#   1. simulate the scenario: config.yaml carries the TRUE IMU noise and GNSS std;
#   2. make two wrong configs from it: ARW, VRW, gyro and accelerometer in-run bias std times 3
#      (x3) and times 1/3 (d3), with gnss.std_scale_ned [3, 3, 3] (resp. 1/3 each);
#   3. `tune` each wrong config, then `compare` the true config, each wrong config and each
#      tuned config (config_tuned.yaml); `smooth` the true config once for the cost figure, and
#      `tune` the true config (tune_true: its log_likelihood_config is the KF likelihood of the
#      true noise, the reference for the tuned ones).
# The simulator drops the fixes inside the imposed outages, so the same scenario is simulated
# again without its `outages:` block (same seed: identical IMU, truth, initial state and GNSS
# noise draws) and every config reads that complete gnss file (gnss_all.txt) while keeping
# gnss.outages: the outage fixes are then withheld from every estimator (and from tune) and
# score the holdout (err/std, inside-95 share).
# Then benchmarks/tune_aggregate.py OUT prints the markdown tables. Steps whose output exists
# are skipped, so a larger SEEDS reuses a smaller run in the same OUT.
# Usage: benchmarks/tune.sh [SEEDS] [OUT]   (binary: $MEMSGINS, else build/memsgins)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-2}
out=${2:-out/tune_bench}
bin=${MEMSGINS:-build/memsgins}
presets=(default consumer)
mkdir -p "$out"
failures="$out/failures.txt"
touch "$failures"

# run LABEL CMD...: a failing step is logged to failures.txt and the campaign goes on.
run() {
  local label=$1
  shift
  local rc=0
  "$@" > "$out/last.log" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "$label: exit $rc ($*)" >> "$failures"
    tail -n 5 "$out/last.log" | sed 's/^/    /' >> "$failures"
    return 1
  fi
}

# Keep only the JSON and the report of an output folder (the .nav, std and figure files of
# every run would take ~0.5 GB per seed and preset).
prune() {
  find "$1" -maxdepth 1 -type f ! -name '*.json' ! -name '*.md' ! -name '*.yaml' -delete
}

# wrong_config SRC FACTOR DST: the four noise vectors and gnss.std_scale_ned times FACTOR.
wrong_config() {
  python3 - "$1" "$2" "$3" <<'PY'
import re, sys
from fractions import Fraction
src, f, dst = sys.argv[1], float(Fraction(sys.argv[2])), sys.argv[3]
t = open(src).read()

def scale(m):
    vals = [float(v) * f for v in m.group(2).split(",")]
    return m.group(1) + "[" + ", ".join(repr(v) for v in vals) + "]"

for key in ("arw_deg_per_sqrt_h", "vrw_mps_per_sqrt_h", "gyro_bias_std_deg_per_h",
            "accel_bias_std_mgal"):
    t, n = re.subn(r"(?m)^(\s+%s:\s*)\[([^\]]*)\]" % key, scale, t)
    if n != 1:
        sys.exit("%s: imu_noise.%s not found once" % (src, key))
line = "  std_scale_ned: [%r, %r, %r]" % (f, f, f)
t, n = re.subn(r"(?m)^[ \t]+std_scale_ned:.*$", line, t)
if n == 0:
    t, n = re.subn(r"(?m)^gnss:[ \t]*$", "gnss:\n" + line, t)
if n != 1:
    sys.exit("%s: no gnss: section" % src)
open(dst, "w").write(t)
PY
}

for preset in "${presets[@]}"; do
  scenario=data/scenarios/$preset.yaml
  # The scenario without its outages (for the complete GNSS file).
  full_scenario="$out/$preset/scenario_no_outages.yaml"
  mkdir -p "$out/$preset"
  python3 - "$scenario" "$full_scenario" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
t, n = re.subn(r"(?m)^outages:[ \t]*\n(?:(?:[ \t]+.*)?\n)*", "", t)
if n != 1:
    sys.exit(sys.argv[1] + ": no outages: block")
open(sys.argv[2], "w").write(t)
PY
  for seed in $(seq 1 "$seeds"); do
    d="$out/$preset/s$seed"
    mkdir -p "$d"
    echo "$(date -u +%T) $preset seed $seed" >&2
    if [ ! -f "$d/sim/config_true.yaml" ]; then
      run "$preset s$seed simulate" "$bin" -q simulate "$scenario" --out "$d/sim" --seed "$seed" || continue
      run "$preset s$seed simulate (no outages)" \
        "$bin" -q simulate "$full_scenario" --out "$d/full" --seed "$seed" || continue
      cp "$d/full/gnss.txt" "$d/sim/gnss_all.txt"
      rm -rf "$d/full"
      sed 's|^\([[:space:]]*gnss_path:[[:space:]]*\)"gnss.txt"|\1"gnss_all.txt"|' \
        "$d/sim/config.yaml" > "$d/sim/config_true.yaml"
      grep -q 'gnss_path: "gnss_all.txt"' "$d/sim/config_true.yaml"
    fi
    [ -f "$d/sim/config_x3.yaml" ] || wrong_config "$d/sim/config_true.yaml" 3 "$d/sim/config_x3.yaml"
    [ -f "$d/sim/config_d3.yaml" ] || wrong_config "$d/sim/config_true.yaml" 1/3 "$d/sim/config_d3.yaml"

    if [ ! -f "$d/tune_true/tune.json" ]; then
      run "$preset s$seed tune true" "$bin" -q tune "$d/sim/config_true.yaml" --out "$d/tune_true" || true
    fi
    if [ ! -f "$d/smooth_true/summary.json" ]; then
      run "$preset s$seed smooth true" "$bin" -q smooth "$d/sim/config_true.yaml" --out "$d/smooth_true" &&
        prune "$d/smooth_true"
    fi
    if [ ! -f "$d/cmp_true/comparison.json" ]; then
      run "$preset s$seed compare true" "$bin" -q compare "$d/sim/config_true.yaml" --out "$d/cmp_true" &&
        prune "$d/cmp_true"
    fi
    for start in x3 d3; do
      if [ ! -f "$d/tune_$start/tune.json" ]; then
        run "$preset s$seed tune $start" "$bin" -q tune "$d/sim/config_$start.yaml" --out "$d/tune_$start" || true
      fi
      if [ ! -f "$d/cmp_$start/comparison.json" ]; then
        run "$preset s$seed compare $start" "$bin" -q compare "$d/sim/config_$start.yaml" --out "$d/cmp_$start" &&
          prune "$d/cmp_$start"
      fi
      if [ -f "$d/tune_$start/config_tuned.yaml" ] && [ ! -f "$d/cmp_tuned_$start/comparison.json" ]; then
        run "$preset s$seed compare tuned $start" \
          "$bin" -q compare "$d/tune_$start/config_tuned.yaml" --out "$d/cmp_tuned_$start" &&
          prune "$d/cmp_tuned_$start"
      fi
    done
  done
done
rm -f "$out/last.log"
if [ -s "$failures" ]; then
  echo "failures (see $failures):" >&2
  cat "$failures" >&2
fi
python3 benchmarks/tune_aggregate.py "$out" "$seeds"
