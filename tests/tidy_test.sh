#!/usr/bin/env bash
# The clang-tidy gate (docs/architecture.md, "Gates"): .clang-tidy's short list over every file of
# the rooms (engine, ingest, query, eval, cli). Prints each finding; exit 1 if any.
# Each target is checked as one translation unit, the unity file CMake writes for it
# (CMAKE_UNITY_BUILD), so that the headers its files share are parsed and matched once per target
# instead of once per file: about 5 minutes of one core instead of 45.
# Without clang-tidy the gate is skipped (exit 77), unless LOST3DSG_REQUIRE_TIDY=1 (CI).
# Usage: tests/tidy_test.sh SOURCE_DIR WORK_DIR
set -euo pipefail
source_dir=$(cd "$1" && pwd)
work_dir=$2
if ! command -v clang-tidy >/dev/null; then
  echo "tidy: clang-tidy is not installed (apt-get install clang-tidy)"
  [ "${LOST3DSG_REQUIRE_TIDY:-0}" = 1 ] && exit 1
  exit 77
fi
cmake -S "$source_dir" -B "$work_dir" -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=0 \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
# The unity files of the rooms' targets; those of the tests and benchmarks include other folders.
mapfile -t units < <(grep -l -E "^#include \"$source_dir/(engine|ingest|query|eval|cli)/" \
  "$work_dir"/CMakeFiles/*.dir/Unity/unity_*_cxx.cxx)
echo "tidy: ${#units[@]} units"
# bugprone-suspicious-include is off here only: a unity file includes .cpp files by design.
status=0
printf '%s\n' "${units[@]}" |
  xargs -P "$(nproc)" -n 1 clang-tidy -p "$work_dir" --config-file="$source_dir/.clang-tidy" \
    --checks=-bugprone-suspicious-include --warnings-as-errors='*' --quiet \
    >"$work_dir/tidy.log" 2>&1 || status=1
grep -v -E '^[0-9]+ warnings? (and [0-9]+ errors? )?generated\.$' "$work_dir/tidy.log" || true
findings=$(grep -c -E ': (warning|error): ' "$work_dir/tidy.log" || true)
echo "tidy: $findings findings"
[ "$status" -eq 0 ] && [ "$findings" -eq 0 ]
