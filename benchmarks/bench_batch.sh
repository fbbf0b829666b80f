#!/usr/bin/env bash
# bench_batch.sh PYTHON VDBVOX DATA_DIR [--quick] — jobs per second of a
# 50-mesh manifest: vdbvox batch sequential and --jobs 2, and vdbvox.batch on
# a local 2-CPU Ray cluster, with Ray's per-task overhead (bench_batch.py, run
# by the interpreter the Python module was built for), recorded like every
# script benchmark (bench_common.sh).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/bench_common.sh"
python="$1"
shift
bench_args "$@"
args=("$vdbvox" "$data")
[ "$preset" = quick ] && args+=(--quick)
"$python" "$here/bench_batch.py" "${args[@]}" | bench_record bench_batch
