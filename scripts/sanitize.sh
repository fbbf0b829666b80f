#!/usr/bin/env bash
# scripts/sanitize.sh — the reliability stage of the test command: builds the
# "asan" preset (clang, ASan + UBSan, libFuzzer targets; CUDA off) in
# build-asan/ and runs the whole default test suite under the sanitizers,
# including a 4-second libFuzzer smoke run per loader.  Any sanitizer report
# fails the test that triggered it.
#
#   scripts/sanitize.sh            build + default tests under ASan/UBSan
#   scripts/sanitize.sh --fuzz     also the full fuzz label (60 s per target;
#                                  VDBVOX_FUZZ_SECONDS=N to change it)
# Environment: VDBVOX_ASAN_BUILD_DIR (default <repo>/build-asan), VDBVOX_JOBS.
# Packages (clang, libclang-rt-dev) are installed by scripts/setup.sh.
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VDBVOX_ASAN_BUILD_DIR:-$repo_root/build-asan}"
jobs="${VDBVOX_JOBS:-$(nproc 2>/dev/null || echo 2)}"
full_fuzz=0
if [ "${1:-}" = "--fuzz" ]; then full_fuzz=1; fi

launcher=()
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$repo_root}"
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
extra=()
if [ -n "${VDBVOX_FUZZ_SECONDS:-}" ]; then extra+=(-DVDBVOX_FUZZ_SECONDS="$VDBVOX_FUZZ_SECONDS"); fi
cmake -S "$repo_root" -B "$build_dir" --preset asan "${launcher[@]}" "${extra[@]}" >/dev/null
cmake --build "$build_dir" --parallel "$jobs"
echo "sanitize: built $build_dir (ASan + UBSan + libFuzzer)"

# detect_leaks: our code must not leak; abort_on_error gives ctest a failure.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer; fi
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE '^(benchmark|fuzz)$'
if [ "$full_fuzz" = 1 ]; then
  ctest --test-dir "$build_dir" --output-on-failure -L '^fuzz$'
fi
