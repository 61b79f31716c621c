#!/usr/bin/env bash
# Configures and builds AinB Studio in Release with -j2 into build/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$ROOT/build" -j2 2>&1 | grep -vE '^\[ *[0-9]+%\]|^-- |Consolidate compiler generated|Scanning dependencies' || true
test -x "$ROOT/build/bin/ainb" && test -x "$ROOT/build/bin/ainb-studio"
