#!/usr/bin/env bash
# Regenerates docs/results.md and its plots with the shipped models on the
# shared test split (build first: scripts/build.sh). Extra arguments go to
# `ainb eval` (e.g. --max-conditions 100 for a quicker run).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/eval"
"$ROOT/build/bin/ainb" eval --split test --samples 10 --seed 1 --out "$OUT" "$@"
mkdir -p "$ROOT/docs/results"
cp "$OUT"/*.png "$ROOT/docs/results/"
sed 's#](\([a-z_0-9]*\.png\))#](results/\1)#g' "$OUT/report.md" > "$ROOT/docs/results.md"
echo "wrote docs/results.md and docs/results/*.png"
