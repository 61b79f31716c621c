#!/usr/bin/env bash
# Configures and builds AinB Studio in Release with -j2 into build/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
# Progress lines are filtered out; the build's own exit status is kept, so a
# failed compile fails this script (and never runs the previous binaries).
status=0
cmake --build "$ROOT/build" -j2 2>&1 | { grep -vE '^\[ *[0-9]+%\]|^-- |Consolidate compiler generated|Scanning dependencies' || true; } || status=$?
if [ "$status" -ne 0 ]; then
  echo "build.sh: the build failed (exit $status); see the errors above" >&2
  exit "$status"
fi
test -x "$ROOT/build/bin/ainb" && test -x "$ROOT/build/bin/ainb-studio"
