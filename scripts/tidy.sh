#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy) on the given C++ files, or on every .cpp file of the rooms, with a
# compile database it configures in build-tidy/. About 20 s per file on one core.
# Usage: scripts/tidy.sh [FILE...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-tidy/compile_commands.json ]; then
  cmake -S . -B build-tidy -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
fi
if (($# == 0)); then
  mapfile -t files < <(git ls-files 'engine/*.cpp' 'ingest/*.cpp' 'query/*.cpp' 'eval/*.cpp' 'cli/*.cpp')
else
  files=("$@")
fi
printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 1 clang-tidy -p build-tidy --quiet
