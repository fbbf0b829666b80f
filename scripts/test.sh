#!/usr/bin/env bash
# scripts/test.sh — the README's test command: install the packages, check
# the formatting (scripts/format.sh --check: an unformatted file fails the run
# before anything is built), build (idempotent), run every ctest test except
# the benchmark suite and the long fuzz runs, then
# the same suite again under ASan + UBSan with libFuzzer smoke runs
# (scripts/sanitize.sh; VDBVOX_SKIP_SANITIZERS=1 skips that stage).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo_root/scripts/setup.sh" --packages-only
"$repo_root/scripts/format.sh" --check
"$repo_root/scripts/setup.sh"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
jobs="${VDBVOX_JOBS:-$(nproc 2>/dev/null || echo 2)}"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE '^(benchmark|fuzz)$' "$@"
if [ "${VDBVOX_SKIP_SANITIZERS:-0}" != "1" ]; then
  "$repo_root/scripts/sanitize.sh"
fi
