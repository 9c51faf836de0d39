#!/usr/bin/env bash
# Installs memsgins's build and runtime dependencies from Debian 12 packages.
#   ./scripts/install-deps.sh              build, tests, benchmarks, figures
#   ./scripts/install-deps.sh --sanitize   also the ASan/UBSan runtimes of g++ (scripts/sanitize.sh)
#   ./scripts/install-deps.sh --fuzz       also clang with its libFuzzer and sanitizer runtimes
#                                          and llvm-symbolizer (scripts/fuzz.sh)
# Safe to run again: only missing packages are installed (nothing is fetched when none is).
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config
  libceres-dev libeigen3-dev libgeographiclib-dev libsuitesparse-dev
  libyaml-cpp-dev libcli11-dev libfmt-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev gnuplot-nox time
)
for arg in "$@"; do
  case "$arg" in
    # g++ 12's AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer runtimes;
    # build-essential brings them already, named here so that the sanitizer build's needs are
    # written down.
    --sanitize) pkgs+=(libasan8 liblsan0 libubsan1) ;;
    # clang/clang++ (clang-14 on Debian 12); libclang-rt-14-dev holds libclang_rt.fuzzer and
    # clang's ASan/UBSan runtimes (only recommended by clang-14, so not pulled in with
    # --no-install-recommends); llvm-14 holds llvm-symbolizer for readable reports.
    --fuzz) pkgs+=(clang libclang-rt-14-dev llvm-14) ;;
    *) echo "install-deps: unknown option '$arg' (--sanitize, --fuzz)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
