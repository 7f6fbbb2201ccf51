#!/usr/bin/env bash
# tests/fuzz_query_parser.sh: runs the query parser's libFuzzer target (fuzz/query_parser_fuzz.cpp,
# the build's target query_parser_fuzz) for a fixed number of inputs with a fixed seed, starting
# from every query of the golden files and every earlier finding (FINDINGS, one per line, each
# fixed and kept so it is replayed first). A fixed count, not a time budget, so CI's verdict does
# not depend on its speed; libFuzzer's order still varies with the folder's listing, so a run may
# find what another missed: add the finding to FINDINGS with its fix.
# Fails on any crash, hang, sanitizer report, leak or broken round trip (the target aborts on
# those), keeping the input that caused it; prints how many inputs ran.
# Usage: fuzz_query_parser.sh FUZZER DICT GOLDEN_DIR FINDINGS RUNS   (ctest: fuzz_query_parser)
# Exit status: 0 no finding; 1 a finding; 77 no fuzzer was built (clang++ or its libFuzzer runtime
# is missing: ctest reports the test as skipped; ./setup.sh installs both).
set -uo pipefail

if [ $# -ne 5 ]; then
  echo "usage: $0 FUZZER DICT GOLDEN_DIR FINDINGS RUNS" >&2
  exit 2
fi
fuzzer=$1 dict=$2 golden=$3 findings=$4 runs=$5

if [ ! -x "$fuzzer" ]; then
  echo "fuzz_query_parser: skipped: no fuzz target built (needs clang++ and libclang-rt-dev)"
  exit 77
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/corpus"
n=0
while IFS= read -r line; do
  printf '%s' "${line#* }" >"$work/corpus/golden-$n"
  n=$((n + 1))
done < <(grep -hE '^(query|table|error) ' "$golden"/*.test)
while IFS= read -r line; do
  printf '%s' "$line" >"$work/corpus/finding-$n"
  n=$((n + 1))
done <"$findings"

# Findings are written next to where ctest runs us (the build's tests folder), not into $work.
artifacts="$PWD/fuzz_query_parser-"
"$fuzzer" -dict="$dict" -max_len=512 -runs="$runs" -seed=1 -timeout=10 \
  -print_final_stats=1 -artifact_prefix="$artifacts" "$work/corpus" >"$work/log" 2>&1
status=$?

grep -E '^(Done|stat::number_of_executed_units|stat::new_units_added)' "$work/log" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$work/log"
  echo "fuzz_query_parser: FAILED (exit $status) after seeding $n golden queries and findings; the input is" \
    "in ${artifacts}*; replay: $fuzzer ${artifacts}<file>"
  exit 1
fi
echo "fuzz_query_parser: no finding in ${runs} inputs from $n golden queries and findings"
