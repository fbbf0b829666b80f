#!/usr/bin/env bash
# bench_vdb_shadows.sh — a self-shadowed fog volume against OpenVDB's
# vdb_render (issue 22): cortex_smoke.vdb from ../shared/data at 800x600
# (--quick 400x300), 2 threads, median of 3.  vdb_render with its defaults
# (diffuse shader: a shadow march with -shadowstep 3 voxels per light sample);
# vdbvox `render --mode accumulate --shadows` (exact transmittance from every
# voxel sample towards the light, memoized per voxel for the frame), the same
# with --shadow-block 2 (light per 2^3 block: 8x fewer shadow rays, error
# bounded by test_cpu_renderer's ShadowBlocks test), and without shadows.  Times: vdb_render's "ray-tracing ... completed in",
# vdbvox's render_ms.  Usage: bench_vdb_shadows.sh VDBVOX SHARED_DATA_DIR [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
smoke="$data/vdb/cortex_smoke.vdb"
[ -f "$smoke" ] || bench_skip bench_vdb_shadows "$smoke is not present"
command -v vdb_render >/dev/null || bench_skip bench_vdb_shadows "vdb_render is not installed"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
threads=2
size=$([ "$preset" = quick ] && echo 400x300 || echo 800x600)
vr=(); lit=(); block=(); flat=()
for i in 1 2 3; do
  t=$(vdb_render "$smoke" "$work/vr.png" -res "$size" -cpus "$threads" -v 2>&1 | awk '/ray-tracing/ {getline; print $(NF-1)}')
  vr+=("$(python3 -c "print(float('$t') * 1000.0)")")
  "$vdbvox" render "$smoke" -o "$work/lit.png" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --stats-json "$work/l.json" > /dev/null
  lit+=("$(python3 -c "import json; print(json.load(open('$work/l.json'))['render']['render_ms'])")")
  "$vdbvox" render "$smoke" -o "$work/block.png" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --shadow-block 2 --stats-json "$work/b.json" > /dev/null
  block+=("$(python3 -c "import json; print(json.load(open('$work/b.json'))['render']['render_ms'])")")
  "$vdbvox" render "$smoke" -o "$work/flat.png" --size "$size" --threads "$threads" --mode accumulate \
      --stats-json "$work/f.json" > /dev/null
  flat+=("$(python3 -c "import json; print(json.load(open('$work/f.json'))['render']['render_ms'])")")
done
mvr=$(median "${vr[@]}"); mlit=$(median "${lit[@]}"); mblock=$(median "${block[@]}"); mflat=$(median "${flat[@]}")
echo "cortex_smoke.vdb, $size, $threads threads, median of 3"
printf "%-40s %10s %10s\n" "renderer" "ms" "speed-up"
printf "%-40s %10.1f %10s\n" "vdb_render (diffuse, shadowstep 3)" "$mvr" "1.0"
printf "%-40s %10.1f %10.2f\n" "vdbvox accumulate --shadows (exact)" "$mlit" "$(ratio "$mvr" "$mlit")"
printf "%-40s %10.1f %10.2f\n" "vdbvox --shadows --shadow-block 2" "$mblock" "$(ratio "$mvr" "$mblock")"
printf "%-40s %10.1f %10.2f\n" "vdbvox accumulate, no shadows" "$mflat" "$(ratio "$mvr" "$mflat")"
target "$(ratio "$mvr" "$mlit")" 5 "accumulate with exact shadows at least 5x faster than vdb_render"
target "$(ratio "$mvr" "$mblock")" 5 "accumulate with --shadow-block 2 at least 5x faster than vdb_render"
python3 - "$mvr" "$mlit" "$mflat" "$size" "$threads" "$preset" "$mblock" <<'PY' | bench_record bench_vdb_shadows
import json, sys
vr, lit, flat, block = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[7])
size, threads = sys.argv[4], int(sys.argv[5])
print(json.dumps({
  "preset": sys.argv[6],
  "settings": {"volume": "cortex_smoke.vdb", "image": size, "threads": threads, "repetitions": 3},
  "peers": [{"name": "vdb_render", "version": "",
             "command": "vdb_render cortex_smoke.vdb out.png -res %s -cpus %d -v" % (size, threads)}],
  "tables": [{"name": "shadows", "caption": "fog volume with shadows, %s, %d threads, median of 3" % (size, threads),
              "columns": ["renderer", "ms", "speedup"],
              "rows": [["vdb_render (diffuse, shadowstep 3)", vr, 1.0],
                       ["vdbvox accumulate --shadows (exact)", lit, vr / lit],
                       ["vdbvox --shadows --shadow-block 2", block, vr / block],
                       ["vdbvox accumulate, no shadows", flat, vr / flat]]}]}))
PY
