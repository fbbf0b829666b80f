#!/usr/bin/env bash
# bench_winding.sh — solid voxelization of real meshes by winding number
# (issue 19), against libigl's fast winding number in the same run.
#
# Rows: the open Stanford bunny (bun_zipper.ply, 5 holes) solid at RES on 2
# threads (target <= 1 s; stretch <= 300 ms); the closed armadillo by the
# exact path and forced through the winding path (target <= 3x, same voxels);
# evaluations per solid voxel.  Peer: libigl's igl.fast_winding_number (PyPI
# `libigl`, in build/venv-bench) over every voxel centre inside the bunny's
# bounding box — what a user without our column stretches evaluates; only
# that one call is timed (its hierarchy build and the queries, on the
# machine's cores; the mesh and the query array prepared beforehand).  The inside sets are compared outside |w - 0.5| < 0.01.
# Times are vdbvox's voxelize_ms (the solid step, without load and build),
# median of 3.  Usage: bench_winding.sh VDBVOX_BINARY SHARED_DATA_DIR [RES] [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
bunny="$data/meshes/stanford/bunny/bun_zipper.ply"
arm="$data/meshes/stanford/armadillo/libigl_armadillo.obj"
for f in "$bunny" "$arm"; do [ -f "$f" ] || bench_skip bench_winding "$f is not present"; done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
threads=2

# voxelize MESH METHOD OUT: median voxelize_ms of 3, and the stats of the last run in $work/s.json.
voxelize() {
  local times=()
  for i in 1 2 3; do
    "$vdbvox" convert "$1" "$3" --res "$res" --solid="$2" --threads "$threads" --stats-json "$work/s.json" \
      > /dev/null 2> "$work/err.txt" || { cat "$work/err.txt"; exit 1; }
    times+=("$(python3 -c "import json; print(json.load(open('$work/s.json'))['stages']['voxelize_ms'])")")
  done
  median "${times[@]}"
}
stage() { python3 -c "import json; print(json.load(open('$work/s.json'))['stages'].get('$1', ''))"; }

bunny_ms=$(voxelize "$bunny" auto "$work/bunny.mxo")
bunny_voxels=$("$vdbvox" info "$work/bunny.mxo" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['active_voxels'])")
bunny_evals=$(stage winding_evaluations); bunny_method=$(stage solid_method)
[ "$bunny_method" = winding ] || { echo "bench_winding: the open bunny did not take the winding path"; exit 1; }
arm_exact_ms=$(voxelize "$arm" exact "$work/arm_exact.mxo")
arm_wind_ms=$(voxelize "$arm" winding "$work/arm_winding.mxo")
arm_evals=$(stage winding_evaluations)
count() { "$vdbvox" info "$1" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['active_voxels'])"; }
arm_exact_voxels=$(count "$work/arm_exact.mxo"); arm_wind_voxels=$(count "$work/arm_winding.mxo")
[ "$arm_exact_voxels" = "$arm_wind_voxels" ] || { echo "bench_winding: the closed armadillo's winding solid ($arm_wind_voxels) differs from its exact solid ($arm_exact_voxels)"; exit 1; }

# The peer, in its own environment (created on first use).
venv="$(dirname "$vdbvox")/../venv-bench"
peer_ms=""; peer_queries=""; peer_disagree=""; peer_band=""; peer_version=""; peer_why=""
# Installed by the full benchmark only: the quick one (part of the default
# test run) never reaches for the network, it uses the peer when present.
if [ "$preset" = full ] && { [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import igl, numpy" 2> /dev/null; }; then
  { python3 -m venv "$venv" && "$venv/bin/pip" install -q libigl numpy; } > "$work/pip.txt" 2>&1 || true
fi
[ -f "$work/pip.txt" ] || echo "not installed: the quick preset does not install it (the full benchmark does)" > "$work/pip.txt"
if "$venv/bin/python" -c "import igl, numpy" 2> /dev/null; then
  "$vdbvox" convert "$bunny" "$work/bunny.binvox" --res "$res" --solid --threads "$threads" > /dev/null 2>&1
  read -r peer_ms peer_queries peer_disagree peer_band peer_version < <("$venv/bin/python" - "$bunny" "$work/bunny.binvox" <<'PY'
import sys, time, numpy as np, igl
mesh, binvox = sys.argv[1], sys.argv[2]
V, F = igl.read_triangle_mesh(mesh)
with open(binvox, "rb") as f:
    assert f.readline().strip() == b"#binvox 1"
    dims = trans = scale = None
    while True:
        line = f.readline().strip()
        if line.startswith(b"dim"): dims = [int(v) for v in line.split()[1:]]
        elif line.startswith(b"translate"): trans = np.array([float(v) for v in line.split()[1:]])
        elif line.startswith(b"scale"): scale = float(line.split()[1])
        elif line == b"data": break
    raw = np.frombuffer(f.read(), dtype=np.uint8)
n = dims[0]
ours = np.repeat(raw[::2], raw[1::2]).astype(bool).reshape((n, n, n)).transpose(0, 2, 1)  # x, z, y -> x, y, z
h = scale / n
lo, hi = V.min(axis=0), V.max(axis=0)
axes = [np.arange(n) for _ in range(3)]
centre = [trans[a] + (axes[a] + 0.5) * h for a in range(3)]
keep = [np.nonzero((centre[a] >= lo[a]) & (centre[a] <= hi[a]))[0] for a in range(3)]
ix, iy, iz = np.meshgrid(*keep, indexing="ij")
ix, iy, iz = ix.ravel(), iy.ravel(), iz.ravel()
Q = np.stack([centre[0][ix], centre[1][iy], centre[2][iz]], axis=1)
F = np.ascontiguousarray(F, dtype=np.int64)
Q = np.ascontiguousarray(Q)
t0 = time.perf_counter()
w = igl.fast_winding_number(V, F, Q)  # one call: it builds its hierarchy, then answers every query
ms = (time.perf_counter() - t0) * 1000.0
band = np.abs(w - 0.5) < 0.01
disagree = int(np.count_nonzero(((w >= 0.5) != ours[ix, iy, iz]) & ~band))
import importlib.metadata
print(ms, len(Q), disagree, int(np.count_nonzero(band)), importlib.metadata.version("libigl"))
PY
)
else
  peer_why="libigl could not be installed into $venv (pip: $(tail -1 "$work/pip.txt" 2>/dev/null))"
fi

echo "solid voxelization at $res, $threads threads, median of 3 (voxelize_ms)"
printf "%-34s %10s %12s %12s %10s\n" "case" "ms" "voxels" "evaluations" "evals/vox"
printf "%-34s %10.1f %12s %12s %10.4f\n" "bunny (open), winding" "$bunny_ms" "$bunny_voxels" "$bunny_evals" "$(ratio "$bunny_evals" "$bunny_voxels")"
printf "%-34s %10.1f %12s %12s %10s\n" "armadillo (closed), exact" "$arm_exact_ms" "$arm_exact_voxels" "0" "0"
printf "%-34s %10.1f %12s %12s %10.4f\n" "armadillo (closed), winding" "$arm_wind_ms" "$arm_wind_voxels" "$arm_evals" "$(ratio "$arm_evals" "$arm_wind_voxels")"
if [ -n "$peer_ms" ]; then
  printf "%-34s %10.1f %12s %12s %10s\n" "libigl fast_winding_number (bunny)" "$peer_ms" "-" "$peer_queries" "-"
  echo "inside sets: $peer_disagree disagreements outside the band, $peer_band queries within 0.01 of 0.5"
  target "$(ratio "$peer_ms" "$bunny_ms")" 10 "bunny solid at least 10x faster than libigl fast_winding_number"
else
  echo "peer not measured: $peer_why"
fi
target "$(python3 -c "print(1000.0 / $bunny_ms)")" 1 "open bunny solid at $res <= 1 s"
target "$(python3 -c "print(3.0 / ($arm_wind_ms / $arm_exact_ms))")" 1 "armadillo winding <= 3x exact"
python3 - "$preset" "$res" "$threads" "$bunny_ms" "$bunny_voxels" "$bunny_evals" "$arm_exact_ms" "$arm_wind_ms" \
  "$arm_exact_voxels" "$arm_evals" "${peer_ms:-}" "${peer_queries:-}" "${peer_disagree:-}" "${peer_band:-}" \
  "${peer_version:-}" "${peer_why:-}" <<'PY' | bench_record bench_winding
import json, sys
a = sys.argv[1:]
preset, res, threads = a[0], int(a[1]), int(a[2])
bms, bvox, bev, aex, awi, avox, aev = float(a[3]), int(a[4]), int(a[5]), float(a[6]), float(a[7]), int(a[8]), int(a[9])
rows = [["bunny (open)", "winding", bms, bvox, bev, bev / bvox],
        ["armadillo (closed)", "exact", aex, avox, 0, 0.0],
        ["armadillo (closed)", "winding", awi, avox, aev, aev / avox]]
record = {"preset": preset, "settings": {"resolution": res, "threads": threads, "repetitions": 3},
          "tables": [{"name": "solids", "caption": "solid voxelization at %d, %d threads, median of 3" % (res, threads),
                      "columns": ["mesh", "method", "voxelize_ms", "voxels", "evaluations", "evaluations_per_voxel"],
                      "rows": rows}], "peers": [], "skipped": []}
if a[10]:
    record["peers"].append({"name": "libigl", "version": a[14],
                            "command": "igl.fast_winding_number(V, F, Q) over every voxel centre in the bunny's box"})
    record["tables"].append({"name": "peer", "caption": "libigl fast winding number over the bunny's box centres",
                             "columns": ["ms", "queries", "disagreements", "band_queries", "speedup"],
                             "rows": [[float(a[10]), int(a[11]), int(a[12]), int(a[13]), float(a[10]) / bms]]})
else:
    record["skipped"].append({"what": "libigl peer", "why": a[15]})
print(json.dumps(record))
PY
