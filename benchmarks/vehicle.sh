#!/usr/bin/env bash
# Land-vehicle constraints (issue 8) on the simulated car drives: each scenario is simulated,
# then `memsgins compare` runs without (--vehicle none) and with (--vehicle car) the
# constraints. Prints a markdown table per scenario: the RMS over outages of the per-outage
# maximum horizontal error of KF, RTS and the smoother and its reduction, the error at the
# outages' first epoch (the GNSS-aided floor that the bracketed estimators cannot go below),
# the estimated mounting and the still intervals found.
# Usage: benchmarks/vehicle.sh [OUT] [SCENARIO ...]   (needs build/memsgins)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/vehicle}
shift || true
scenarios=("$@")
if [ ${#scenarios[@]} -eq 0 ]; then
  scenarios=(data/scenarios/car_industrial.yaml data/scenarios/car_consumer.yaml
             data/scenarios/car_nonstop.yaml)
fi
bin=${MEMSGINS_BIN:-./build/memsgins}
mkdir -p "$out"
for sc in "${scenarios[@]}"; do
  name=$(basename "$sc" .yaml)
  "$bin" -q simulate "$sc" --out "$out/$name"
  for v in none car; do
    "$bin" -q compare "$out/$name/config.yaml" --out "$out/$name/$v" --vehicle "$v" > /dev/null
  done
  python3 - "$out/$name" "$name" <<'PY'
import json, sys, math
d, name = sys.argv[1], sys.argv[2]
a = json.load(open(d + "/none/comparison.json"))
b = json.load(open(d + "/car/comparison.json"))

def floor(run, est):
    # Horizontal error at the first epoch of each outage, RMS over the outages.
    path = f"{d}/{run}/{est}.nav"
    truth = {}
    for line in open(d + "/truth.nav"):
        f = line.split()
        if f and not line.startswith("#"):
            truth[round(float(f[1]), 3)] = (float(f[2]), float(f[3]))
    est_pos = {}
    for line in open(path):
        f = line.split()
        if f and not line.startswith("#"):
            est_pos[round(float(f[1]), 3)] = (float(f[2]), float(f[3]))
    s, n = 0.0, 0
    for o in b["outages"]:
        t = min((t for t in est_pos if t >= o[0]), default=None)
        if t is None or t not in truth:
            continue
        (la, lo), (lb, lob) = truth[t], est_pos[t]
        dn = math.radians(lb - la) * 6378137.0
        de = math.radians(lob - lo) * 6378137.0 * math.cos(math.radians(la))
        s += dn * dn + de * de
        n += 1
    return math.sqrt(s / n) if n else float("nan")

still = b.get("vehicle", {}).get("still_intervals", {})
print(f"\n{name}: {len(b['outages'])} outages, {still.get('count', 0)} still intervals "
      f"({still.get('total_s', 0):.1f} s)\n")
print("| estimator | outage drift none [m] | with car [m] | reduction | error at outage start, car [m] | mounting pitch / yaw [deg] |")
print("|---|---|---|---|---|---|")
for e in ["kf", "rts", "fg"]:
    x = a["estimators"][e]["errors"]["outage_rms_of_max_horizontal_m"]
    y = b["estimators"][e]["errors"]["outage_rms_of_max_horizontal_m"]
    m = b["estimators"][e]["vehicle"]["mounting_rpy_deg"]
    print(f"| {e} | {x:.3f} | {y:.3f} | {x / y:.2f}x | {floor('car', e):.3f} | {m[1]:.3f} / {m[2]:.3f} |")
PY
done
