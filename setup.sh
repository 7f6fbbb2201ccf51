#!/usr/bin/env bash
# Sets up lost3dsg on a fresh Debian 12 machine: system packages, models, build, model files.
# Idempotent: a second run installs nothing, fetches nothing and rebuilds only what changed.
#   ./setup.sh                 install packages (if missing), fetch models, build into ./build
# Environment: LOST3DSG_DATA (model folder, default ./data), BUILD_DIR (default ./build),
#              BUILD_TYPE (default RelWithDebInfo, with line tables only: -g1), SKIP_MODELS=1 (no
#              model fetch),
#              LOST3DSG_EXTRA_PACKAGES (more Debian packages, e.g. clang-tidy for its gate),
#              LOST3DSG_FUZZ_BUILD=1 (also the ingest fuzzer's sanitizer build, BUILD_DIR/fuzz-ingest:
#              about 10 CPU-minutes more; ctest fuzz_ingest runs it, CI does).
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake pkg-config git ca-certificates
  libsqlite3-dev sqlite3 libeigen3-dev nlohmann-json3-dev libcurl4-openssl-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev libopencv-dev libpcl-dev libpng-dev libreadline-dev
  wordnet-base nodejs npm
  # clang with its libFuzzer and sanitizer runtime (only a recommendation of clang): the fuzz test
  clang libclang-rt-dev
  # the formatting gate (tests/format_test.sh)
  clang-format
)
read -r -a extra_packages <<<"${LOST3DSG_EXTRA_PACKAGES:-}"
packages+=("${extra_packages[@]}")

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# npm may come from outside Debian (e.g. a preinstalled Node.js); accept any working npm.
if command -v npm >/dev/null 2>&1; then
  missing=("${missing[@]/nodejs}"); missing=("${missing[@]/npm}")
fi
read -r -a missing <<<"${missing[*]}"
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ "${SKIP_MODELS:-0}" != 1 ]; then
  scripts/fetch-models.sh
fi

build_dir=${BUILD_DIR:-build}
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  # -g1: full debug info made a third of the compile time and most of the 1.4 GB of the tests'
  # binaries; line tables still name the function and line of every frame of a backtrace.
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
fi
cmake --build "$build_dir" -j"$(nproc)"
if [ "${LOST3DSG_FUZZ_BUILD:-0}" = 1 ]; then
  if [ ! -f "$build_dir/fuzz-ingest/CMakeCache.txt" ]; then
    cmake -S . -B "$build_dir/fuzz-ingest" -DCMAKE_CXX_COMPILER=clang++ -DLOST3DSG_FUZZ=ON \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo
  fi
  cmake --build "$build_dir/fuzz-ingest" --target ingest_fuzz -j"$(nproc)"
fi

# Convert the downloads once into the engine's memory-mappable model files (skipped when valid).
if [ "${SKIP_MODELS:-0}" != 1 ]; then
  "$build_dir/lost3dsg" models convert
fi
