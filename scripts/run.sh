#!/usr/bin/env bash
# Sets up, builds and runs the main job: the studio on the shipped models and
# the built-in history clip. With no display it runs the same job headless
# through the studio's scripted mode: predicts 5 futures (kick after a Walk
# transition, 90 degree turn), shows sample 1 beside the inertialization
# transition and writes out/studio.png, out/studio.glb (skinned body, one
# animation: history + transition + target), out/studio_filmstrip.png and
# out/session.json.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh"
bash "$ROOT/scripts/build.sh"
mkdir -p "$ROOT/out"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec "$ROOT/build/bin/ainb-studio" "$@"
fi
echo "run: no display; running the studio headless (OSMesa, scripted)"
OUT="$ROOT/out"
cat > "$OUT/main_job.txt" <<SCRIPT
load builtin
set action kick
set gait Walk
set samples 5
set seed 1
set turn 90
predict
wait
select 0
compare inertialization
seek 150
frames 2
screenshot $OUT/studio.png
export_glb $OUT/studio.glb
filmstrip $OUT/studio_filmstrip.png
save $OUT/session.json
SCRIPT
"$ROOT/build/bin/ainb-studio" --headless --script "$OUT/main_job.txt" "$@"
