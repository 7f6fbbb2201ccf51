#!/usr/bin/env bash
# Every C++ file of the repository is as clang-format (.clang-format) writes it. Prints the files
# that are not; exit 1 if any. Fix with: clang-format -i FILE.
# Usage: tests/format_test.sh SOURCE_DIR
set -euo pipefail
cd "$1"
command -v clang-format >/dev/null || { echo "format: clang-format is not installed (./setup.sh)"; exit 1; }
unformatted=0
while IFS= read -r file; do
  if ! clang-format --dry-run --Werror "$file" >/dev/null 2>&1; then
    echo "format: $file is not clang-formatted"
    unformatted=$((unformatted + 1))
  fi
done < <(git ls-files '*.cpp' '*.h')
echo "format: $unformatted files differ from clang-format"
[ "$unformatted" -eq 0 ]
