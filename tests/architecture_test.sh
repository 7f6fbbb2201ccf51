#!/usr/bin/env bash
# The walls between rooms (docs/architecture.md): each room includes only its own headers and
# those of the rooms it may use. Prints every include that crosses a wall; exit 1 if any does.
# Usage: tests/architecture_test.sh SOURCE_DIR
set -euo pipefail
cd "$1"
# room: the rooms its files may include, besides its own.
declare -A allowed=(
  [engine/base]=""
  [engine/image]=""
  [engine/embedding]="engine/base"
  [engine/similarity]="engine/base"
  [engine/store]="engine/base engine/embedding engine/similarity"
  [engine/tracking]="engine/base engine/embedding engine/similarity engine/store engine/perception"
  [engine/export]="engine/base engine/similarity engine/store"
  [engine/perception]="engine/base"
  [engine/draw]="engine/base engine/image engine/similarity engine/store engine/export"
  [ingest]="engine/base engine/image engine/embedding engine/similarity engine/store engine/tracking engine/perception"
  [query]="engine/base engine/embedding engine/similarity engine/store engine/tracking engine/draw"
  [eval]="engine/base engine/perception engine/image engine/embedding engine/similarity engine/store engine/tracking engine/export engine/draw ingest"
)
crossings=0
for room in "${!allowed[@]}"; do
  while IFS=: read -r file line text; do
    target=$(sed -E 's/#include "((engine\/[a-z_]+)|([a-z_]+))\/.*/\1/' <<<"$text")
    [ "$target" = "$room" ] && continue
    case " ${allowed[$room]} " in *" $target "*) continue ;; esac
    echo "$file:$line: $room may not include $target ($text)"
    crossings=$((crossings + 1))
  done < <(grep -rnE '^#include "[a-z_]+/' "$room" --include=*.h --include=*.cpp || true)
done
echo "architecture: $crossings includes cross a wall"
[ "$crossings" -eq 0 ]
