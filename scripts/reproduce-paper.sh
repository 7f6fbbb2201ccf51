#!/usr/bin/env bash
# Reproduces the paper's tables on simulated scenarios and writes the measured tables:
#   Table 1 (detections / deletions / updates per level) and Table 2 (LSF ablation), for the
#   `paper` and `default` profiles, beside the paper's numbers; the memory footprint; and the
#   noise sweeps (metrics against miss rate and paraphrase rate, PNG plots).
# Usage: scripts/reproduce-paper.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  where `lost3dsg` was built (default: build)
#   OUT_DIR    where tables.md, tables.json, noise.md, noise.json and the plots go
#              (default: docs/evaluation)
# Environment: SEEDS (paper suite, default 5), NOISE_SEEDS (noise sweeps, default 2),
#              SKIP_NOISE=1 (tables only).
# Deterministic: the same build gives the same tables.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-docs/evaluation}
bin=$build/lost3dsg
if [ ! -x "$bin" ]; then
  echo "reproduce-paper: $bin not found; build first (./setup.sh or cmake --build $build)" >&2
  exit 2
fi
mkdir -p "$out"
start=$(date +%s)
"$bin" eval --suite paper --seeds "${SEEDS:-5}" --json-out "$out/tables.json" | tee "$out/tables.md"
if [ "${SKIP_NOISE:-0}" != 1 ]; then
  "$bin" eval --suite noise --seeds "${NOISE_SEEDS:-2}" --plots "$out" \
    --json-out "$out/noise.json" | tee "$out/noise.md"
fi
echo "reproduce-paper: done in $(($(date +%s) - start)) s; tables and plots in $out" >&2
