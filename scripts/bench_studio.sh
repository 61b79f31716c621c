#!/usr/bin/env bash
# Studio frame time on this machine's GL (llvmpipe here): predicts 10
# samples, then starts another 10-sample prediction (1000 DDIM steps, so it
# runs long enough) and measures UI frames while it runs. Twice: showing the
# chosen sample (the default view) and with "Show all samples" on (ten
# bodies). Prints the --stats JSON of each (idle and while_predicting: mean,
# p95, max ms; first_frame_ms = start-up, body mesh and shader compilation).
# Usage: scripts/bench_studio.sh [--headless]  (build first: scripts/build.sh)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/bench-studio"
mkdir -p "$OUT"
for view in chosen all; do
  show_all=off
  [ "$view" = all ] && show_all=on
  cat > "$OUT/bench_$view.txt" <<SCRIPT
load builtin
set samples 10
set steps 50
predict
wait
expect_samples 10
show_all $show_all
play
frames 120
set steps 1000
predict
frames 240
cancel
wait
SCRIPT
  "${AINB_BUILD:-$ROOT/build}/bin/ainb-studio" --script "$OUT/bench_$view.txt" --stats "$OUT/stats_$view.json" "$@" >/dev/null
  echo "view: $view"
  cat "$OUT/stats_$view.json"
done
