#!/usr/bin/env bash
# bench_look.sh — voxels against the polygons they came from (issue 22):
# bun_zipper.ply and libigl_armadillo.obj from ../shared/data, voxelized at
# 512^3 with --store-normals (--quick: 256^3, 480x270), compared with the
# Embree render of the mesh at 1920x1080 by `vdbvox compare` (RGB
# premultiplied by alpha): PSNR over the whole image, over the pixels both
# cover (shading) and the fraction only one covers (silhouette) — stored
# normals at --spp 1 and 4, face normals at --spp 1 for reference, and both
# at --spp 1 with shadow rays (the light above the camera).  Also the
# octree's first-hit time with stored against face normals (2 threads,
# median of 9, the two interleaved) and the stored normals' bytes.
# Usage: bench_look.sh VDBVOX SHARED_DATA_DIR [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
bunny="$data/meshes/stanford/bunny/bun_zipper.ply"
armadillo="$data/meshes/stanford/armadillo/libigl_armadillo.obj"
for m in "$bunny" "$armadillo"; do [ -f "$m" ] || bench_skip bench_look "$m is not present"; done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
threads=2
res=$([ "$preset" = quick ] && echo 256 || echo 512)
size=$([ "$preset" = quick ] && echo 480x270 || echo 1920x1080)
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$@"; }
rows=()
for mesh in "$bunny" "$armadillo"; do
  name=$(basename "$mesh"); name=${name%.*}
  "$vdbvox" convert "$mesh" "$work/$name.mxo" --res "$res" --store-normals --stats-json "$work/c.json" > /dev/null 2>&1
  normals=$(json "$work/c.json" "d['volume']['stored_normals']")
  nbytes=$(json "$work/c.json" "d['volume']['normal_bytes']")
  voxels=$(json "$work/c.json" "d['volume']['active_voxels']")
  tree=$(json "$work/c.json" "d['volume']['memory_bytes']")
  for cfg in "stored 1" "stored 4" "face 1" "stored 1 --shadows" "face 1 --shadows"; do
    set -- $cfg
    "$vdbvox" compare "$mesh" "$work/$name.mxo" -o "$work/c.png" --size "$size" --threads "$threads" \
        --normals "$1" --spp "$2" ${3:-} --stats-json "$work/p.json" > /dev/null 2>&1
    rows+=("$name $1${3:++shadows} $2 $(json "$work/p.json" "d['psnr_db']") $(json "$work/p.json" "d['shading_psnr_db']") $(json "$work/p.json" "d['silhouette_pixels']")")
  done
  st=(); fa=()
  for i in 1 2 3 4 5 6 7 8 9; do
    for n in stored face; do
      "$vdbvox" render "$work/$name.mxo" -o "$work/r.png" --size "$size" --threads "$threads" --normals "$n" \
          --stats-json "$work/r.json" > /dev/null
      t=$(json "$work/r.json" "d['render']['render_ms']")
      if [ "$n" = stored ]; then st+=("$t"); else fa+=("$t"); fi
    done
  done
  rows+=("$name time $(median "${st[@]}") $(median "${fa[@]}") $normals $nbytes $voxels $tree")
done
printf '%s\n' "${rows[@]}" > "$work/rows.txt"
python3 - "$work/rows.txt" "$res" "$size" "$threads" "$preset" <<'PY' | tee "$work/record.json" | python3 -c '
import json, sys
r = json.load(sys.stdin)
for t in r["tables"]:
    print(t["caption"]); print("  ".join(t["columns"]))
    for row in t["rows"]: print("  ".join(str(v) for v in row))' >&2
import json, sys
lines = [l.split() for l in open(sys.argv[1]) if l.strip()]
res, size, threads, preset = int(sys.argv[2]), sys.argv[3], int(sys.argv[4]), sys.argv[5]
look, cost = [], []
for l in lines:
    if l[1] == "time":
        stored, face, n, nb, vox, tree = float(l[2]), float(l[3]), int(l[4]), int(l[5]), int(l[6]), int(l[7])
        cost.append([l[0], stored, face, stored / face, n, nb / n, tree / vox])
    else:
        num = lambda v: float("inf") if v.startswith("inf") else float(v)
        look.append([l[0], l[1], int(l[2]), num(l[3]), num(l[4]), float(l[5])])
print(json.dumps({
  "preset": preset,
  "settings": {"resolution": res, "image": size, "threads": threads, "repetitions": 3},
  "tables": [
    {"name": "look", "caption": "voxels (octree, %d^3) against Embree on the mesh, %s" % (res, size),
     "columns": ["mesh", "normals", "spp", "psnr_db", "shading_psnr_db", "silhouette"], "rows": look},
    {"name": "cost", "caption": "first hit with stored against face normals, %s, %d threads, median of 9, interleaved; "
                                "bytes per stored normal beside the octree's bytes per voxel" % (size, threads),
     "columns": ["mesh", "stored_ms", "face_ms", "ratio", "normals", "bytes_per_normal", "octree_bytes_per_voxel"],
     "rows": cost}]}))
PY
bench_record bench_look < "$work/record.json"
