#!/usr/bin/env bash
# scripts/demo.sh — the README's main command: set up and build (idempotent),
# then run the main job on the built-in scene: built in every backend and
# rendered with each (the images must match), one table of what each costs,
# and out/demo.png, out/demo.mxo and out/demo-stats.json.  Extra arguments go
# to `vdbvox demo` (e.g. --backend vdb --res 256 --size 1920x1080).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo_root/scripts/setup.sh"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
cd "$repo_root"
"$build_dir/bin/vdbvox" demo --out-dir out "$@"
