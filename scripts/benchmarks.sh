#!/usr/bin/env bash
# scripts/benchmarks.sh — the benchmark report in one command: set up and
# build (scripts/setup.sh: packages incl. matplotlib, Release build), run the
# suite (`ctest -L benchmark`, full sizes; each benchmark writes its JSON
# record into build/bench-results/full/), then scripts/bench_report.py turns
# the records into docs/BENCHMARKS.md, its plots (docs/benchmarks/*.png) and
# CSV files (build/bench-results/full/csv/).
#
#   scripts/benchmarks.sh                 # everything, full sizes (about 15 minutes on 2 cores)
#   scripts/benchmarks.sh --quick         # the small preset; report in build/bench-results/quick/
#   scripts/benchmarks.sh -R bench_grid   # re-run some benchmarks (ctest -R), report from all records
#   scripts/benchmarks.sh --report-only   # only regenerate the report from the records there
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
preset=full; label=benchmark; run=1; ctest_args=()
for a in "$@"; do
  case "$a" in
    --quick) preset=quick; label=bench-quick ;;
    --report-only) run=0 ;;
    *) ctest_args+=("$a") ;;
  esac
done
results="$build_dir/bench-results/$preset"
if [ "$run" = 1 ]; then
  # With the Python module (its venv, Ray included when it installs), as the
  # test command builds it, so bench_python and bench_batch run too.
  "$repo_root/scripts/setup.sh" --packages-only
  python="$("$repo_root/scripts/python-env.sh")"
  export VDBVOX_CMAKE_ARGS="-DVDBVOX_WITH_PYTHON=ON -DPython_EXECUTABLE=$python ${VDBVOX_CMAKE_ARGS:-}"
  "$repo_root/scripts/setup.sh"
  # One benchmark at a time (-j1): they time themselves and must not share the cores.
  ctest --test-dir "$build_dir" --output-on-failure -j1 -L "^$label\$" "${ctest_args[@]}"
fi
out="$repo_root/docs/BENCHMARKS.md"
[ "$preset" = quick ] && out="$results/report/BENCHMARKS.md"
# Debian's interpreter carries Debian's matplotlib (python3-matplotlib).
python=python3
if [ -x /usr/bin/python3 ] && /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then python=/usr/bin/python3; fi
"$python" "$repo_root/scripts/bench_report.py" "$results" --out "$out"
