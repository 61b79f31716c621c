#!/usr/bin/env bash
# Regenerates the golden images of the renderer tests from the current build.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/build.sh"
AINB_UPDATE_GOLDENS=1 ctest --test-dir "$ROOT/build" -R '^Golden\.' --output-on-failure
echo "goldens updated in tests/renderer/goldens: look at them before committing"
