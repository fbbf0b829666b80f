#!/usr/bin/env bash
# bench_vdb_render.sh — our renderer against OpenVDB's vdb_render on the same
# model, resolution, camera and image size (ctest label benchmark).
#
# The model is a watertight mesh (the libigl armadillo) turned into a level set
# by `vdb_tool -mesh2ls d=RES`; vdb_render ray-traces that level set, and
# vdbvox renders the voxels on its zero crossing (vdbvox convert, surface
# import) with the octree and NanoVDB views.  Times: vdb_render's own
# "ray-tracing ... completed in" figure, and vdbvox's render_ms; median of 5.
# Usage: bench_vdb_render.sh VDBVOX_BINARY SHARED_DATA_DIR [RES] [--quick]
# (--quick: the preset, d=128 and 480x270 unless RES is given.)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
mesh="$data/meshes/stanford/armadillo/libigl_armadillo.obj"
if [ ! -f "$mesh" ]; then bench_skip bench_vdb_render "$mesh is not present"; fi
for tool in vdb_tool vdb_render python3; do
  command -v "$tool" >/dev/null || { bench_skip bench_vdb_render "$tool is not installed"; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
threads=2
size=$([ "$preset" = quick ] && echo 480x270 || echo 1920x1080)
camera="0.3,0.2,1.2"
target="0,0,0"
fov=45

vdb_tool -read "$mesh" -mesh2ls d="$res" -write "$work/model_ls.vdb" > /dev/null
"$vdbvox" convert "$work/model_ls.vdb" "$work/model.mxo" > /dev/null

# One timed render each, in ms, from CAMERA into OUT (vdb_render's own
# "ray-tracing ... completed in" figure; vdbvox's render_ms).
vdb_render_ms() {
  local t
  t=$(vdb_render "$work/model_ls.vdb" "$2" -res "$size" -cpus "$threads" -translate "$1" \
        -lookat "$target" -fov "$fov" -v 2>&1 | awk '/ray-tracing/ {getline; print $(NF-1)}')
  python3 -c "print(float('$t') * 1000.0)"
}
vdbvox_ms() { # INPUT CAMERA OUT
  "$vdbvox" render "$1" -o "$3" --size "$size" --threads "$threads" --camera "$2" \
      --look-at "$target" --fov "$fov" --stats-json "$3.json" > /dev/null
  python3 -c "import json; print(json.load(open('$3.json'))['render']['render_ms'])"
}

vr=() ; oc=() ; nv=()
for i in 1 2 3 4 5; do
  vr+=("$(vdb_render_ms "$camera" "$work/vdb_render.png")")
  oc+=("$(vdbvox_ms "$work/model.mxo" "$camera" "$work/octree.png")")
  nv+=("$(vdbvox_ms "$work/model_ls.vdb" "$camera" "$work/nano.png")")
done
# Same voxels, same image from both of our views (the check before any figure).
cmp -s "$work/octree.png" "$work/nano.png" || { echo "bench_vdb_render: octree and NanoVDB images differ"; exit 1; }
voxels=$("$vdbvox" info "$work/model.mxo" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['active_voxels'])")
mvr=$(median "${vr[@]}"); moc=$(median "${oc[@]}"); mnv=$(median "${nv[@]}")
echo "model: libigl armadillo, level set d=$res via vdb_tool; $voxels surface voxels; $size, $threads threads, first hit"
printf "%-22s %10s %10s\n" "renderer" "ms" "speed-up"
printf "%-22s %10.1f %10s\n" "vdb_render (level set)" "$mvr" "1.0"
printf "%-22s %10.1f %10.2f\n" "vdbvox octree" "$moc" "$(ratio "$mvr" "$moc")"
printf "%-22s %10.1f %10.2f\n" "vdbvox NanoVDB view" "$mnv" "$(ratio "$mvr" "$mnv")"
target "$(ratio "$mvr" "$moc")" 10 "octree at least 10x faster than vdb_render"

# Eight views orbiting the model (issue 22: 10x on every camera, not the best
# one): the camera above at the same distance and height, every 45 degrees;
# median of 5 per view and renderer (3 left single runs at 9-12x on this machine's noise).
orbit_rows="$work/orbit.txt"
: > "$orbit_rows"
for angle in 0 45 90 135 180 225 270 315; do
  cam=$(python3 -c "import math; a=math.radians($angle); r=math.hypot(0.3, 1.2); print('%.6f,0.2,%.6f' % (r*math.sin(a), r*math.cos(a)))")
  v=(); o=(); n=()
  for i in 1 2 3 4 5; do
    v+=("$(vdb_render_ms "$cam" "$work/vr_o.png")")
    o+=("$(vdbvox_ms "$work/model.mxo" "$cam" "$work/oc_o.png")")
    n+=("$(vdbvox_ms "$work/model_ls.vdb" "$cam" "$work/nv_o.png")")
  done
  echo "$angle $cam $(median "${v[@]}") $(median "${o[@]}") $(median "${n[@]}")" >> "$orbit_rows"
done
echo "eight orbit views (median of 5 each):"
printf "%6s %12s %10s %10s %10s %9s %9s\n" "angle" "camera" "vdb_render" "octree" "nanovdb" "oct x" "nano x"
while read -r angle cam v o n; do
  printf "%6s %12s %10.1f %10.1f %10.1f %9.2f %9.2f\n" "$angle" "$cam" "$v" "$o" "$n" "$(ratio "$v" "$o")" "$(ratio "$v" "$n")"
done < "$orbit_rows"
worst=$(python3 -c "import sys; print(min(float(l.split()[2]) / float(l.split()[3]) for l in open('$orbit_rows')))")
target "$worst" 10 "octree at least 10x faster than vdb_render on every orbit view"
python3 - "$res" "$mvr" "$moc" "$mnv" "$voxels" "$size" "$threads" "$camera" "$fov" "$(vdb_render -version 2>&1 | head -1)" "$preset" "$orbit_rows" <<'PY' | bench_record bench_vdb_render
import json, sys
res, vr, oc, nv, voxels = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
size, threads, camera, fov, version = sys.argv[6], int(sys.argv[7]), sys.argv[8], float(sys.argv[9]), sys.argv[10]
orbit = []
for line in open(sys.argv[12]):
    angle, cam, v, o, n = line.split()
    orbit.append([int(angle), cam, float(v), float(o), float(n), float(v) / float(o), float(v) / float(n)])
print(json.dumps({
  "preset": sys.argv[11],
  "settings": {"mesh": "libigl_armadillo.obj", "resolution": res, "voxels": voxels, "image": size,
               "threads": threads, "camera": camera, "look_at": "0,0,0", "fov": fov, "repetitions": 5},
  "peers": [{"name": "vdb_render", "version": version,
             "command": "vdb_render model_ls.vdb out.png -res %s -cpus %d -translate %s -lookat 0,0,0 -fov %g -v"
                        % (size, threads, camera, fov)},
            {"name": "vdb_tool", "version": "", "command": "vdb_tool -read libigl_armadillo.obj -mesh2ls d=%d -write model_ls.vdb" % res}],
  "tables": [{"name": "renderers", "caption": "first hit at %s, %d threads, median of 5" % (size, threads),
              "columns": ["renderer", "ms", "speedup"],
              "rows": [["vdb_render (level set)", vr, 1.0], ["vdbvox octree", oc, vr / oc],
                       ["vdbvox NanoVDB view", nv, vr / nv]]},
             {"name": "orbit", "caption": "eight orbit views, first hit at %s, %d threads, median of 5" % (size, threads),
              "columns": ["angle", "camera", "vdb_render_ms", "octree_ms", "nanovdb_ms", "octree_speedup",
                          "nanovdb_speedup"],
              "rows": orbit}]}))
PY
