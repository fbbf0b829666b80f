#!/usr/bin/env bash
# bench_cost_image.sh — the per-pixel cost image (the thesis's Fig. 26): the
# bunny voxelized at RES into the octree, rendered first hit at 1920x1080 on
# 2 threads with --heatmap (traversal steps per pixel, black = none, white =
# the frame's maximum), plus the frame's mean and max steps per ray.  The
# image goes beside the JSON record as cost_heatmap.png (and the render as
# cost_render.png) for docs/BENCHMARKS.md.  (ctest label benchmark)
# Usage: bench_cost_image.sh VDBVOX_BINARY SHARED_DATA_DIR [RES] [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
size=$([ "$preset" = quick ] && echo 480x270 || echo 1920x1080)
mesh="$data/meshes/stanford/bunny/bun_zipper.ply"
if [ ! -f "$mesh" ]; then bench_skip bench_cost_image "$mesh is not present"; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
out="${VDBVOX_BENCH_RESULTS:-$work}"
"$vdbvox" convert "$mesh" "$work/bunny.mxo" --res "$res" > /dev/null
"$vdbvox" render "$work/bunny.mxo" -o "$work/render.png" --heatmap "$work/heatmap.png" --size "$size" --threads 2 \
    --stats-json "$work/stats.json" > /dev/null
for f in render.png heatmap.png; do [ -s "$work/$f" ] || { echo "bench_cost_image: $f was not written"; exit 1; }; done
cp "$work/heatmap.png" "$out/cost_heatmap.png.tmp" && mv "$out/cost_heatmap.png.tmp" "$out/cost_heatmap.png"
cp "$work/render.png" "$out/cost_render.png.tmp" && mv "$out/cost_render.png.tmp" "$out/cost_render.png"
python3 - "$work/stats.json" "$res" "$size" "$preset" <<'PY' | tee "$work/record.json" | python3 -c "
import json, sys; r = json.load(sys.stdin)['tables'][0]['rows'][0]
print('bunny %d^3 octree, %s: mean %.2f / max %d steps per ray, %.1f ms' % tuple(r[:5]))"
import json, sys
stats = json.load(open(sys.argv[1]))["render"]
print(json.dumps({
  "preset": sys.argv[4],
  "settings": {"mesh": "bun_zipper.ply", "resolution": int(sys.argv[2]), "image": sys.argv[3], "threads": 2,
               "heatmap": "cost_heatmap.png", "render": "cost_render.png"},
  "tables": [{"name": "cost", "caption": "traversal steps per ray over the frame (octree, first hit)",
              "columns": ["resolution", "image", "mean_steps", "max_steps", "render_ms"],
              "rows": [[int(sys.argv[2]), sys.argv[3], stats["mean_steps_per_ray"], stats["max_steps_per_ray"],
                        stats["render_ms"]]]}]}))
PY
bench_record bench_cost_image < "$work/record.json"
