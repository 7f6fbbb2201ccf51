#!/usr/bin/env bash
# tests/fuzz_ingest.sh: runs the ingest's libFuzzer target (fuzz/ingest_fuzz.cpp, built with
# AddressSanitizer and UndefinedBehaviorSanitizer by `./setup.sh` when LOST3DSG_FUZZ_BUILD=1, into
# BUILD/fuzz-ingest) for a fixed number of inputs with a fixed seed. It starts from the streams in
# fuzz/ingest_seeds/, the bundled example, every line of tests/data/malformed_lines.jsonl and every
# earlier finding (fuzz/ingest_findings/*.jsonl, each fixed and kept so it is replayed first).
# Fails on any crash, hang (10 s per input), sanitizer report, leak, exception that leaves the
# per-line boundary, line unaccounted for or integrity problem (the target aborts on those),
# keeping the input that caused it; prints how many inputs and lines ran.
# Usage: fuzz_ingest.sh FUZZER SOURCE_DIR RUNS                   (ctest: fuzz_ingest)
# Exit status: 0 no finding; 1 a finding; 77 the target is not built (ctest reports the test as
# skipped), unless LOST3DSG_REQUIRE_FUZZ=1 (CI), which makes that a failure.
set -uo pipefail

if [ $# -ne 3 ]; then
  echo "usage: $0 FUZZER SOURCE_DIR RUNS" >&2
  exit 2
fi
fuzzer=$1 source_dir=$2 runs=$3

if [ ! -x "$fuzzer" ]; then
  echo "fuzz_ingest: skipped: $fuzzer is not built (LOST3DSG_FUZZ_BUILD=1 ./setup.sh builds it)"
  [ "${LOST3DSG_REQUIRE_FUZZ:-0}" = 1 ] && exit 1
  exit 77
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/corpus" "$work/seeds"
cp "$source_dir"/fuzz/ingest_seeds/* "$source_dir/examples/paper_scene.jsonl" "$work/seeds/"
cp "$source_dir"/fuzz/ingest_findings/*.jsonl "$work/seeds/" 2>/dev/null
n=0
while IFS= read -r line; do
  printf '%s\n' "$line" >"$work/seeds/malformed-$n"
  n=$((n + 1))
done <"$source_dir/tests/data/malformed_lines.jsonl"

# The database of each input is written and read again: in memory when /dev/shm allows.
[ -w /dev/shm ] && export TMPDIR=/dev/shm
# Findings are written next to where ctest runs us (the build's tests folder), not into $work.
artifacts="$PWD/fuzz_ingest-"
"$fuzzer" -dict="$source_dir/fuzz/ingest.dict" -max_len=8192 -runs="$runs" -seed=1 -timeout=10 \
  -print_final_stats=1 -artifact_prefix="$artifacts" "$work/corpus" "$work/seeds" >"$work/log" 2>&1
status=$?

grep -E '^(Done|stat::number_of_executed_units|stat::new_units_added|ingest_fuzz: [0-9])' \
  "$work/log" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$work/log"
  echo "fuzz_ingest: FAILED (exit $status); the input is in ${artifacts}*; replay: $fuzzer" \
    "${artifacts}<file>"
  exit 1
fi
echo "fuzz_ingest: no finding in ${runs} inputs"
