#!/usr/bin/env bash
# Studio frame time on this machine's GL (llvmpipe here): predicts 10
# samples, then starts another 10-sample prediction (1000 DDPM steps, so it
# runs long enough) and measures UI frames while it runs. Prints the
# --stats JSON (idle and while_predicting: mean, p95, max ms).
# Usage: scripts/bench_studio.sh [--headless]  (build first: scripts/build.sh)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/bench-studio"
mkdir -p "$OUT"
cat > "$OUT/bench.txt" <<SCRIPT
load builtin
set samples 10
set steps 50
predict
wait
expect_samples 10
play
frames 120
set steps 1000
predict
frames 240
cancel
wait
SCRIPT
"${AINB_BUILD:-$ROOT/build}/bin/ainb-studio" --script "$OUT/bench.txt" --stats "$OUT/stats.json" "$@" >/dev/null
cat "$OUT/stats.json"
