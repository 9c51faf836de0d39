#!/usr/bin/env bash
# Installs the dependencies (Debian 12 packages) and builds memsgins in Release into build/.
# MEMSGINS_TARGETS="memsgins" builds only those targets (the demo needs only the CLI).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
targets=()
for t in ${MEMSGINS_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
