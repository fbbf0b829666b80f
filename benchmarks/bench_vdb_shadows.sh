#!/usr/bin/env bash
# bench_vdb_shadows.sh — a self-shadowed fog volume against OpenVDB's
# vdb_render (issue 22): cortex_smoke.vdb from ../shared/data at 800x600
# (--quick 400x300), 2 threads, median of 3.  vdb_render with its defaults
# (diffuse shader: a shadow march with -shadowstep 3 voxels per light sample);
# vdbvox `render --mode accumulate --shadows` (exact transmittance from every
# voxel sample towards the light, memoized per voxel for the frame), the same
# with --shadow-block 2 and 4 (light per 2^3 / 4^3 block: 8x / 64x fewer
# shadow rays, error bounded by test_cpu_renderer's ShadowBlocks test and
# measured here against the exact frame: mean absolute error of the 8-bit
# RGB and PSNR, from uncompressed .tga renders), and without shadows.
# Times: vdb_render's "ray-tracing ... completed in", vdbvox's render_ms.
# Usage: bench_vdb_shadows.sh VDBVOX SHARED_DATA_DIR [--quick]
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
vr=(); lit=(); block=(); block4=(); flat=()
for i in 1 2 3; do
  t=$(vdb_render "$smoke" "$work/vr.png" -res "$size" -cpus "$threads" -v 2>&1 | awk '/ray-tracing/ {getline; print $(NF-1)}')
  vr+=("$(python3 -c "print(float('$t') * 1000.0)")")
  "$vdbvox" render "$smoke" -o "$work/lit.png" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --stats-json "$work/l.json" > /dev/null
  lit+=("$(python3 -c "import json; print(json.load(open('$work/l.json'))['render']['render_ms'])")")
  "$vdbvox" render "$smoke" -o "$work/block.png" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --shadow-block 2 --stats-json "$work/b.json" > /dev/null
  block+=("$(python3 -c "import json; print(json.load(open('$work/b.json'))['render']['render_ms'])")")
  "$vdbvox" render "$smoke" -o "$work/block4.png" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --shadow-block 4 --stats-json "$work/b4.json" > /dev/null
  block4+=("$(python3 -c "import json; print(json.load(open('$work/b4.json'))['render']['render_ms'])")")
  "$vdbvox" render "$smoke" -o "$work/flat.png" --size "$size" --threads "$threads" --mode accumulate \
      --stats-json "$work/f.json" > /dev/null
  flat+=("$(python3 -c "import json; print(json.load(open('$work/f.json'))['render']['render_ms'])")")
done
mvr=$(median "${vr[@]}"); mlit=$(median "${lit[@]}"); mblock=$(median "${block[@]}"); mflat=$(median "${flat[@]}")
mblock4=$(median "${block4[@]}")
# The blocks' error against the exact light, on the same frame.
for b in 1 2 4; do
  "$vdbvox" render "$smoke" -o "$work/err$b.tga" --size "$size" --threads "$threads" --mode accumulate --shadows \
      --shadow-block "$b" > /dev/null
done
errors() { # TGA_A TGA_B: "mean absolute error (0..1) <TAB> PSNR dB" over the RGB of every pixel
  python3 - "$1" "$2" <<'PY'
import math, sys
def pixels(path):
    d = open(path, "rb").read()
    assert d[2] == 2 and d[16] == 32, path + ": expected an uncompressed 32-bit TGA"
    w, h = d[12] | d[13] << 8, d[14] | d[15] << 8
    start = 18 + d[0]
    return d[start:start + w * h * 4]
a, b = pixels(sys.argv[1]), pixels(sys.argv[2])
assert len(a) == len(b) and a
total = sq = n = 0
for i in range(0, len(a), 4):
    for c in range(3):
        e = a[i + c] - b[i + c]
        total += abs(e)
        sq += e * e
        n += 1
mse = sq / n / 255.0 ** 2
print("%.6f" % (total / n / 255.0), "%.2f" % (10 * math.log10(1.0 / mse)) if mse > 0 else "inf", sep="\t")
PY
}
IFS=$'\t' read -r e2 p2 <<< "$(errors "$work/err1.tga" "$work/err2.tga")"
IFS=$'\t' read -r e4 p4 <<< "$(errors "$work/err1.tga" "$work/err4.tga")"
echo "cortex_smoke.vdb, $size, $threads threads, median of 3"
printf "%-40s %10s %10s\n" "renderer" "ms" "speed-up"
printf "%-40s %10.1f %10s\n" "vdb_render (diffuse, shadowstep 3)" "$mvr" "1.0"
printf "%-40s %10.1f %10.2f\n" "vdbvox accumulate --shadows (exact)" "$mlit" "$(ratio "$mvr" "$mlit")"
printf "%-40s %10.1f %10.2f   error %s, %s dB\n" "vdbvox --shadows --shadow-block 2" "$mblock" "$(ratio "$mvr" "$mblock")" "$e2" "$p2"
printf "%-40s %10.1f %10.2f   error %s, %s dB\n" "vdbvox --shadows --shadow-block 4" "$mblock4" "$(ratio "$mvr" "$mblock4")" "$e4" "$p4"
printf "%-40s %10.1f %10.2f\n" "vdbvox accumulate, no shadows" "$mflat" "$(ratio "$mvr" "$mflat")"
target "$(ratio "$mvr" "$mlit")" 5 "accumulate with exact shadows at least 5x faster than vdb_render"
target "$(ratio "$mvr" "$mblock")" 5 "accumulate with --shadow-block 2 at least 5x faster than vdb_render"
target "$(ratio "$mvr" "$mblock4")" 5 "accumulate with --shadow-block 4 at least 5x faster than vdb_render"
python3 - "$mvr" "$mlit" "$mflat" "$size" "$threads" "$preset" "$mblock" "$mblock4" "$e2" "$p2" "$e4" "$p4" <<'PY' | bench_record bench_vdb_shadows
import json, sys
vr, lit, flat, block, block4 = (float(sys.argv[i]) for i in (1, 2, 3, 7, 8))
e2, p2, e4, p4 = (float(sys.argv[i]) for i in (9, 10, 11, 12))
size, threads = sys.argv[4], int(sys.argv[5])
print(json.dumps({
  "preset": sys.argv[6],
  "settings": {"volume": "cortex_smoke.vdb", "image": size, "threads": threads, "repetitions": 3},
  "peers": [{"name": "vdb_render", "version": "",
             "command": "vdb_render cortex_smoke.vdb out.png -res %s -cpus %d -v" % (size, threads)}],
  "tables": [{"name": "shadows", "caption": "fog volume with shadows, %s, %d threads, median of 3" % (size, threads),
              "columns": ["renderer", "ms", "speedup", "mean_error", "psnr_db"],
              "rows": [["vdb_render (diffuse, shadowstep 3)", vr, 1.0, None, None],
                       ["vdbvox accumulate --shadows (exact)", lit, vr / lit, 0.0, None],
                       ["vdbvox --shadows --shadow-block 2", block, vr / block, e2, p2],
                       ["vdbvox --shadows --shadow-block 4", block4, vr / block4, e4, p4],
                       ["vdbvox accumulate, no shadows", flat, vr / flat, None, None]]}]}))
PY
