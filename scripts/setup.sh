#!/usr/bin/env bash
# Installs the Debian packages AinB Studio needs (idempotent: quiet and fast
# when everything is already there). Run as root (or with sudo available).
# `setup.sh --tests` also installs what only the tests need: Node.js and the
# Khronos glTF validator (from the npm registry); the main job needs neither.
set -euo pipefail
FOR_TESTS=0
if [[ "${1:-}" == "--tests" ]]; then FOR_TESTS=1; fi

PACKAGES=(
  build-essential cmake pkg-config git
  libtorch-dev libopenblas0-openmp
  libglfw3-dev libglm-dev libimgui-dev libosmesa6-dev python3-glad
  libtinygltf-dev libstb-dev
  libgtest-dev
  libzip-dev zipcmp zipmerge ziptool liblzma-dev
  nlohmann-json3-dev libcli11-dev libcairo2-dev
  xvfb xauth
  clang libclang-rt-14-dev
  python3 python3-numpy
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node.js and npm (for the glTF validator) often come with the machine from
# outside Debian's archive; only when the commands are absent are Debian's
# packages installed.
if ((FOR_TESTS)) && { ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; }; then
  missing+=(nodejs npm)
fi

if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The Khronos glTF validator (npm), used by the tests on every exported file.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if ((FOR_TESTS)) && [[ ! -d "$ROOT/tools/gltf-validator/node_modules/gltf-validator" ]]; then
  echo "setup: installing the glTF validator (npm)"
  (cd "$ROOT/tools/gltf-validator" && npm ci --no-audit --no-fund --silent >/dev/null)
fi
