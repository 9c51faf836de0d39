#!/usr/bin/env bash
# Runs two memsgins binaries on the same configurations and compares their outputs file by
# file: a change meant to keep the results (a refactoring) must leave them identical.
#   benchmarks/compare_outputs.sh BEFORE_BIN AFTER_BIN [OUT]   (OUT: out/compare_outputs)
# Cases (`memsgins compare` with each binary, KF, RTS and the smoother):
#   demo     the demo scenario (data/scenarios/default.yaml, simulated once by BEFORE_BIN)
#   walk     the real walk (data/real/walk_0827.yaml)
#   car      data/scenarios/car_industrial.yaml (simulated once) with --vehicle car
#   kfgins   data/examples/kf-gins.yaml on the demo data (its paths pointed at OUT/demo)
#   obgins   an OB_GINS file on the demo data (written into OUT/configs: Huber GNSS loss)
# Every file of the two output folders is compared byte for byte, except the JSON files
# (comparison.json), compared without their timing and memory fields (seconds,
# total_seconds, stages, the smoother's preintegration_s / solve_s / covariance_s / output_s,
# the still detection's detection_s, peak memory), and report.md, without its tables'
# "time [s]" column. Prints one line per case and exits 1 on any difference.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then
  echo "usage: $0 BEFORE_BIN AFTER_BIN [OUT]" >&2
  exit 2
fi
before=$(realpath "$1")
after=$(realpath "$2")
out=${3:-out/compare_outputs}
mkdir -p "$out/configs"
out=$(realpath "$out")

"$before" -q simulate data/scenarios/default.yaml --out "$out/demo" > /dev/null
"$before" -q simulate data/scenarios/car_industrial.yaml --out "$out/car_data" > /dev/null

sed -e "s|^imupath:.*|imupath: \"$out/demo/imu.txt\"|" \
    -e "s|^gnsspath:.*|gnsspath: \"$out/demo/gnss.txt\"|" \
    -e "s|^outputpath:.*|outputpath: \"$out/configs/kfgins_out\"|" \
    data/examples/kf-gins.yaml > "$out/configs/kf-gins.yaml"
# The demo's sensor (data/examples/kf-gins.yaml) in OB_GINS's layout.
cat > "$out/configs/ob-gins.yaml" <<EOF
imufile: "$out/demo/imu.txt"
gnssfile: "$out/demo/gnss.txt"
outputpath: "$out/configs/obgins_out"
imudatalen: 7
imudatarate: 200
starttime: 356400
endtime: -1
initvel: [0.0, 0.0, 0.0]
initatt: [0.0, 0.0, 30.42]
antlever: [0.5, 0.2, -1.2]
imumodel: {arw: 0.15, vrw: 0.012, gbstd: 2.0, abstd: 3.6, corrtime: 1.0}
EOF

cases=(
  "demo|$out/demo/config.yaml|"
  "walk|data/real/walk_0827.yaml|"
  "car|$out/car_data/config.yaml|--vehicle car"
  "kfgins|$out/configs/kf-gins.yaml|"
  "obgins|$out/configs/ob-gins.yaml|"
)
status=0
for c in "${cases[@]}"; do
  IFS='|' read -r name config extra <<< "$c"
  for which in before after; do
    bin=$before
    [ "$which" = after ] && bin=$after
    rm -rf "$out/$name/$which"
    # shellcheck disable=SC2086
    "$bin" -q compare "$config" --out "$out/$name/$which" $extra > "$out/$name.$which.log" 2>&1
  done
  python3 - "$out/$name/before" "$out/$name/after" "$name" <<'PY' || status=1
import json, os, sys

a, b, name = sys.argv[1:4]

def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out

# Run times and memory: the only fields that may differ between two runs of one binary.
TIMING = {"seconds", "total_seconds", "stages", "preintegration_s", "solve_s", "covariance_s",
          "output_s", "detection_s"}

def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items()
                if k not in TIMING and "peak" not in k and "rss" not in k and "memory" not in k}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x

def without_times(text):
    # The report's tables less their "time [s]" column.
    out, col = [], None
    for line in text.splitlines():
        cells = line.split("|")
        if not line.startswith("|"):
            col = None
        elif col is None:
            col = next((i for i, c in enumerate(cells) if "time [s]" in c), -1)
        elif col >= 0 and col < len(cells):
            cells[col] = ""
        out.append("|".join(cells))
    return out

def same_file(pa, pb, f):
    if f.endswith(".json"):
        return strip(json.load(open(pa))) == strip(json.load(open(pb)))
    if f.endswith("report.md"):
        return without_times(open(pa).read()) == without_times(open(pb).read())
    return open(pa, "rb").read() == open(pb, "rb").read()

fa, fb = files(a), files(b)
diff = sorted(fa ^ fb)
same = 0
for f in sorted(fa & fb):
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if same_file(pa, pb, f):
        same += 1
    else:
        diff.append(f)
kinds = sorted({os.path.splitext(f)[1] or f for f in fa | fb})
if diff:
    print(f"{name:7s} DIFFERENT: {len(diff)} of {len(fa | fb)} files: {', '.join(diff)}")
    sys.exit(1)
print(f"{name:7s} identical: {same} files ({' '.join(kinds)})")
PY
done
exit $status
