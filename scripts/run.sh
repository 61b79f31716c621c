#!/usr/bin/env bash
# Sets up, builds and runs the main job: the studio on the built-in history
# clip. With no display it runs the same job headless and writes
# out/studio.png and out/studio.glb.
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
"$ROOT/build/bin/ainb" info builtin
