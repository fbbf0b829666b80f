#!/usr/bin/env bash
# bench_python.sh PYTHON DATA_DIR [--quick] — the Python module's overhead over
# the C++ core (bench_python.py, run by the interpreter the module was built
# for), recorded like every script benchmark (bench_common.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/bench_common.sh"
python="$1"
shift
bench_args "unused" "$@"
args=("$data")
[ "$preset" = quick ] && args+=(--quick)
"$python" "$here/bench_python.py" "${args[@]}" | bench_record bench_python
