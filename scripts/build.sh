#!/usr/bin/env bash
# Configures and builds AinB Studio in Release with -j2 into build/.
# `build.sh --training-only`: the training-only `ainb` (CMake option
# AINB_TRAINING_ONLY: motion/, ml/, train and info; no GL, glTF, libzip or
# cairo) into build-train/, against Debian's LibTorch (scripts/train_gpu.sh
# builds the same against a CUDA one).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build"
CONFIG=()
if [[ "${1:-}" == "--training-only" ]]; then
  BUILD="$ROOT/build-train"
  CONFIG=(-DAINB_TRAINING_ONLY=ON)
fi
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release "${CONFIG[@]}" >/dev/null
# Progress lines are filtered out; the build's own exit status is kept, so a
# failed compile fails this script (and never runs the previous binaries).
status=0
cmake --build "$BUILD" -j2 2>&1 | { grep -vE '^\[ *[0-9]+%\]|^-- |Consolidate compiler generated|Scanning dependencies' || true; } || status=$?
if [ "$status" -ne 0 ]; then
  echo "build.sh: the build failed (exit $status); see the errors above" >&2
  exit "$status"
fi
if ((${#CONFIG[@]})); then
  test -x "$BUILD/bin/ainb"
else
  test -x "$BUILD/bin/ainb" && test -x "$BUILD/bin/ainb-studio"
fi
