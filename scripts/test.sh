#!/usr/bin/env bash
# scripts/test.sh — the README's test command: install the packages, check
# the formatting (scripts/format.sh --check: an unformatted file fails the run
# before anything is built), make the Python venv build/venv, build
# (idempotent; the Python module included), run every ctest test except
# the benchmark suite, the long fuzz runs and the pip-install check
# (scripts/check-pip-install.sh, label install), then
# the same suite again under ASan + UBSan with libFuzzer smoke runs
# (scripts/sanitize.sh; VDBVOX_SKIP_SANITIZERS=1 skips that stage).
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo_root/scripts/setup.sh" --packages-only
"$repo_root/scripts/format.sh" --check
# The Python module is built in the same build folder, against the venv
# build/venv (scripts/python-env.sh); its pytest suite runs as ctest tests.
python="$("$repo_root/scripts/python-env.sh")"
export VDBVOX_CMAKE_ARGS="-DVDBVOX_WITH_PYTHON=ON -DPython_EXECUTABLE=$python ${VDBVOX_CMAKE_ARGS:-}"
"$repo_root/scripts/setup.sh"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
jobs="${VDBVOX_JOBS:-$(nproc 2>/dev/null || echo 2)}"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE '^(benchmark|fuzz|install)$' "$@"
if [ "${VDBVOX_SKIP_SANITIZERS:-0}" != "1" ]; then
  "$repo_root/scripts/sanitize.sh"
fi
