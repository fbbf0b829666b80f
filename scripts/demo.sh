#!/usr/bin/env bash
# scripts/demo.sh — the README's main command: set up and build (idempotent),
# then run the main job on the built-in scene: out/demo.png, out/demo.vxd and
# out/demo-stats.json, with the statistics printed.  Extra arguments go to
# `vdbvox demo` (e.g. --backend dense --res 256 --size 1920x1080).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo_root/scripts/setup.sh"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
cd "$repo_root"
"$build_dir/bin/vdbvox" demo --out-dir out "$@"
