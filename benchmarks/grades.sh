#!/usr/bin/env bash
# KF vs RTS vs smoother for each IMU grade preset (navigation, tactical, industrial MEMS,
# consumer MEMS) with 30 s and 60 s GNSS outages, from `memsgins montecarlo`: the same 20-min
# drive as data/scenarios/default.yaml (lab-calibrated IMU, 1 Hz GNSS 0.3/0.3/0.5 m) with only
# the preset and the outage length changed (one outage every 180 s from 300 s on).
# Writes OUT/<grade>_<len>s/ (montecarlo.json, montecarlo.md, figures) and a markdown table on
# stdout.
# Usage: benchmarks/grades.sh [RUNS] [OUT] [JOBS]   (needs build/memsgins; MEMSGINS_BIN overrides)
# Each cell is independent: on a cluster run one cell per job, or one run per array task with
# `memsgins montecarlo SCENARIO --only-run $SLURM_ARRAY_TASK_ID --out DIR` and then
# `memsgins montecarlo SCENARIO --runs N --out DIR --aggregate`.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-50}
out=${2:-out/grades}
jobs=${3:-0}
bin=${MEMSGINS_BIN:-./build/memsgins}
base=data/scenarios/default.yaml
mkdir -p "$out"
printf '| grade | outage [s] | estimator | hor. pos RMSE [m] | yaw RMSE [deg] | outage drift RMS [m] | p95 [m] | ANEES pos | ANEES att |\n'
printf '|---|---|---|---|---|---|---|---|---|\n'
for grade in navigation tactical industrial consumer; do
  for len in 30 60; do
    cell="$out/${grade}_${len}s"
    mkdir -p "$cell"
    sed -e "s/^  preset: .*/  preset: $grade/" \
        -e "s/^name: .*/name: ${grade}_${len}s/" \
        -e "s/^  periodic: .*/  periodic: {start_s: 300, length_s: $len, period_s: 180}/" \
        "$base" > "$cell/scenario.yaml"
    "$bin" -q montecarlo "$cell/scenario.yaml" --runs "$runs" --jobs "$jobs" --out "$cell" \
      > "$cell/log.txt" 2>&1 || { echo "| $grade | $len | failed: see $cell/log.txt |"; continue; }
    python3 - "$cell/montecarlo.json" "$grade" "$len" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for name in ("kf", "rts", "fg"):
    e = d["estimators"].get(name)
    if e is None:
        continue
    print(f"| {sys.argv[2]} | {sys.argv[3]} | {name} | {e['position_horizontal_rmse_m']:.3f} | "
          f"{e['yaw_rmse_deg']:.4f} | {e['outage_drift_m']['rms']:.3f} | "
          f"{e['outage_drift_m']['p95']:.3f} | {e['anees_position']['mean']:.2f} | "
          f"{e['anees_attitude']['mean']:.2f} |")
PY
  done
done
echo
echo "runs per cell: $runs (seeds 1..$runs); ANEES 95 % band for $runs runs, 3 dof: see montecarlo.json"
