#!/usr/bin/env bash
# The bundled example: the paper's scene (a laptop, a tape roll, a hammer and a gamepad on a
# workbench; the hammer is moved to a side table while the robot looks away). Ingests it into a
# fresh database, printing every change the engine makes, then exports the final scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${LOST3DSG:-build/lost3dsg}
db=${1:-example.db}
rm -f "$db" "$db-wal" "$db-shm"
"$bin" ingest --verbose "$db" examples/paper_scene.jsonl
echo "--- scene after the last frame ($db):"
"$bin" export "$db" --format json --pretty
