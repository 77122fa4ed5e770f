#!/usr/bin/env bash
# Installs every build and test dependency of wavelux from Debian 12 packages.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -o DPkg::Lock::Timeout=600
$SUDO apt-get install -y -o DPkg::Lock::Timeout=600 --no-install-recommends \
  build-essential cmake ninja-build pkg-config \
  libembree-dev libeigen3-dev libopenvdb-dev libboost-iostreams-dev \
  libopenexr-dev libimath-dev catch2 libtbb-dev libtinyobjloader-dev libtinygltf-dev \
  libcli11-dev nlohmann-json3-dev libfmt-dev libpng-dev libmeshoptimizer-dev \
  clang libclang-rt-14-dev

# The browser viewer and its tests: Debian's Chromium (headless, software WebGL), Node.js and
# npm (kept if the machine already has them), and the npm packages pinned in
# viewer/package-lock.json (three.js for the viewer; gltf-validator and playwright-core for the
# tests), installed into viewer/node_modules.
$SUDO apt-get install -y -o DPkg::Lock::Timeout=600 --no-install-recommends chromium
if ! command -v npm >/dev/null; then
  $SUDO apt-get install -y -o DPkg::Lock::Timeout=600 --no-install-recommends nodejs npm
fi
(cd "$(dirname "$0")/../viewer" && npm ci --no-audit --no-fund)
