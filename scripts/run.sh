#!/usr/bin/env bash
# Sets up, builds and runs the main job: the studio on the built-in history
# clip. With no display it runs the same job headless (out/studio.png,
# out/studio.glb) and a prediction on the shipped models (until the studio
# predicts itself): out/prediction.glb, .json and a filmstrip .png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
bash "$ROOT/scripts/build.sh"
mkdir -p "$ROOT/out"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec "$ROOT/build/bin/ainb-studio" "$@"
fi
echo "run: no display; running the studio headless (OSMesa)"
"$ROOT/build/bin/ainb-studio" --headless --exit-after 30 --screenshot "$ROOT/out/studio.png" --glb "$ROOT/out/studio.glb" "$@"
"$ROOT/build/bin/ainb" predict --action kick --transition Walk --samples 5 --seed 1 \
  --out "$ROOT/out/prediction.glb" --json "$ROOT/out/prediction.json" --render "$ROOT/out/prediction.png"
