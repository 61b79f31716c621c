#!/usr/bin/env bash
# Regenerates docs/results.md and its plots with the shipped models on the
# shared test split, three seeds (build first: scripts/build.sh). Extra
# arguments go to `ainb eval` (e.g. --max-conditions 300 --stride 5, the
# published run; --seeds 1 for a quicker one).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/eval"
seeds=(--seeds 1,2,3)
for a in "$@"; do [[ $a == --seed || $a == --seeds ]] && seeds=(); done
"$ROOT/build/bin/ainb" eval --split test --samples 10 "${seeds[@]}" --image-prefix results/ --out "$OUT" "$@"
mkdir -p "$ROOT/docs/results"
cp "$OUT"/*.png "$ROOT/docs/results/"
cp "$OUT/metrics.json" "$ROOT/docs/results/metrics.json"
cp "$OUT/report.md" "$ROOT/docs/results.md"
echo "wrote docs/results.md, docs/results/metrics.json and docs/results/*.png"
