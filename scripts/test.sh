#!/usr/bin/env bash
# Sets up (Debian packages, glTF validator), builds (the tool and the
# training-only ainb), and runs every test.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" --tests
bash "$ROOT/scripts/build.sh"
bash "$ROOT/scripts/build.sh" --training-only  # checked by the test cli.training_only_build
cd "$ROOT/build"
ctest -j2 --output-on-failure --timeout 900
