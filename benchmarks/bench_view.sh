#!/usr/bin/env bash
# bench_view.sh PYTHON VDBVOX DATA_DIR [--quick] — `vdbvox view` in headless
# Chromium (issue 25): drag to first frame and rest to full frame, through
# the page's own timing (tests/browser/test_viewer.py --bench), recorded like
# every script benchmark (bench_common.sh).  Skips, saying why, where
# Chromium, its driver or Selenium is missing.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/bench_common.sh"
python="$1"
shift
bench_args "$@"
args=("$vdbvox" "$data" --bench)
[ "$preset" = quick ] && args+=(--quick)
"$python" "$here/../tests/browser/test_viewer.py" "${args[@]}" | bench_record bench_view
