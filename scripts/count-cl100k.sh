#!/usr/bin/env bash
# Prints the true cl100k (GPT-4) token count of each file, its final newline left out: the
# figures docs/planning.md ("Counting tokens") measures the estimate's margin with, and
# tests/data/cl100k/counts.tsv records. A tool for people, not for the product: it installs the
# npm package gpt-tokenizer (MIT, cl100k_base ranks) once into ${LOST3DSG_TOKENIZER_DIR:-/tmp/lost3dsg-cl100k}.
# Usage: scripts/count-cl100k.sh FILE...
set -euo pipefail
dir=${LOST3DSG_TOKENIZER_DIR:-/tmp/lost3dsg-cl100k}
if [ ! -d "$dir/node_modules/gpt-tokenizer" ]; then
  mkdir -p "$dir"
  npm install --silent --prefix "$dir" gpt-tokenizer@3 >&2
fi
cat >"$dir/count.mjs" <<'JS'
import { encode } from 'gpt-tokenizer/encoding/cl100k_base';
import fs from 'fs';
for (const file of process.argv.slice(2)) {
  const text = fs.readFileSync(file, 'utf8').replace(/\n$/, '');
  console.log(`${file}\t${encode(text).length}`);
}
JS
files=()
for f in "$@"; do files+=("$(realpath "$f")"); done
cd "$dir" && node count.mjs "${files[@]}"
