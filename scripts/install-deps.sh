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
  libcli11-dev nlohmann-json3-dev libfmt-dev libpng-dev \
  clang libclang-rt-14-dev
