#!/usr/bin/env bash
# scripts/setup.sh — one-command set-up on Debian 12 (run as root, or with sudo).
#
# Installs every Debian package vdbvox needs (idempotent: packages already
# present are not touched and apt is not even consulted), then configures and
# builds a Release build in build/ (override with VDBVOX_BUILD_DIR).
# `scripts/setup.sh --packages-only` stops after the packages.
#
# Environment:
#   VDBVOX_BUILD_DIR   build folder (default: <repo>/build)
#   VDBVOX_BUILD_TYPE  CMake build type (default: Release)
#   VDBVOX_JOBS        parallel build jobs (default: nproc)
#   VDBVOX_SKIP_APT=1  skip the package step (for machines set up another way)
#   VDBVOX_CMAKE_ARGS  extra arguments for the CMake configure step
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
build_type="${VDBVOX_BUILD_TYPE:-Release}"
jobs="${VDBVOX_JOBS:-$(nproc 2>/dev/null || echo 2)}"

# The packages, one per line; keep in step with docs/ARCHITECTURE.md.
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libopenvdb-dev libnanovdb-dev libboost-iostreams-dev libtbb-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libopenimageio-dev libglm-dev libembree-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev
  libcpp-httplib-dev libturbojpeg0-dev chromium chromium-driver
  libopenvdb-tools python3-openvdb python3-matplotlib graphviz
  python3-dev python3-venv
  clang libclang-rt-14-dev llvm-14 clang-format
)

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#packages[@]} Debian packages already installed"
    return
  fi
  echo "setup: installing ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

if [ "${VDBVOX_SKIP_APT:-0}" != "1" ]; then
  if command -v dpkg-query >/dev/null 2>&1; then
    install_packages
  else
    echo "setup: not a Debian system; install the packages listed in $0 yourself" >&2
  fi
fi
if [ "${1:-}" = "--packages-only" ]; then exit 0; fi

launcher=()
# Paths under the checkout hash relative, so a clone elsewhere (CI's fresh
# clone) reuses the cache of an earlier one.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$repo_root}"
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
            -DCMAKE_CUDA_COMPILER_LAUNCHER=ccache)
fi
# CUDA lives outside PATH on a default toolkit install.
if ! command -v nvcc >/dev/null 2>&1 && [ -x /usr/local/cuda/bin/nvcc ]; then
  export PATH="/usr/local/cuda/bin:$PATH"
fi

generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S "$repo_root" -B "$build_dir" "${generator[@]}" \
    -DCMAKE_BUILD_TYPE="$build_type" "${launcher[@]}" ${VDBVOX_CMAKE_ARGS:-}
else
  cmake -S "$repo_root" -B "$build_dir" ${VDBVOX_CMAKE_ARGS:-} >/dev/null
fi
cmake --build "$build_dir" --parallel "$jobs"
echo "setup: built $build_dir ($build_type)"
