#!/usr/bin/env bash
# The README's demo: installs the dependencies, builds, simulates the default scenario (a
# 20-min land drive, industrial MEMS IMU, 1 Hz GNSS with 60 s outages every 180 s) and runs
# `memsgins compare` on it: the table on the terminal, the report in out/demo/output/.
set -euo pipefail
cd "$(dirname "$0")/.."
MEMSGINS_TARGETS=memsgins ./scripts/build.sh
./build/memsgins simulate data/scenarios/default.yaml --out out/demo
./build/memsgins compare out/demo/config.yaml
echo "Open out/demo/output/report.md (figures beside it) to see the comparison."
