#!/usr/bin/env bash
# bench_vdb_tool.sh — whole-process voxelization against OpenVDB's vdb_tool
# (ctest label benchmark; the voxelization issue's 10x target).
#
# vdb_tool -read MESH -mesh2ls d=RES -write x.vdb   against
# vdbvox convert MESH x.mxo --res RES   (and into .vdb), the same mesh and
# resolution, wall-clock of each process including start-up and writing,
# median of 3.  Both must produce a non-empty file (checked).
# Usage: bench_vdb_tool.sh VDBVOX_BINARY SHARED_DATA_DIR [RES] [--quick]
# (--quick: the preset at 128 unless RES is given.)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
mesh="$data/meshes/stanford/bunny/bun_zipper.ply"
if [ ! -f "$mesh" ]; then bench_skip bench_vdb_tool "$mesh is not present"; fi
for tool in vdb_tool python3; do
  command -v "$tool" >/dev/null || { bench_skip bench_vdb_tool "$tool is not installed"; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
seconds() { python3 - "$@" <<'PY'
import subprocess, sys, time
t = time.perf_counter()
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
print(time.perf_counter() - t)
PY
}
vt=(); mx=(); vd=()
for i in 1 2 3; do
  vt+=("$(seconds vdb_tool -read "$mesh" -mesh2ls d="$res" -write "$work/vt.vdb")")
  mx+=("$(seconds "$vdbvox" convert "$mesh" "$work/x.mxo" --res "$res")")
  vd+=("$(seconds "$vdbvox" convert "$mesh" "$work/x.vdb" --res "$res")")
done
for f in vt.vdb x.mxo x.vdb; do [ -s "$work/$f" ] || { echo "bench_vdb_tool: $f was not written"; exit 1; }; done
mvt=$(median "${vt[@]}"); mmx=$(median "${mx[@]}"); mvd=$(median "${vd[@]}")
echo "mesh: bun_zipper.ply at $res; whole process wall-clock, median of 3; $(vdb_tool --version 2>&1 | head -1)"
printf "%-40s %10s %10s\n" "command" "s" "speed-up"
printf "%-40s %10.3f %10s\n" "vdb_tool -mesh2ls d=$res -write x.vdb" "$mvt" "1.0"
printf "%-40s %10.3f %10.2f\n" "vdbvox convert --res $res x.mxo" "$mmx" "$(ratio "$mvt" "$mmx")"
printf "%-40s %10.3f %10.2f\n" "vdbvox convert --res $res x.vdb" "$mvd" "$(ratio "$mvt" "$mvd")"
target "$(ratio "$mvt" "$mmx")" 10 "at least 10x faster than vdb_tool"
python3 - "$res" "$mvt" "$mmx" "$mvd" "$(vdb_tool --version 2>&1 | head -1)" "${vt[*]}" "${mx[*]}" "${vd[*]}" "$preset" <<'PY' | bench_record bench_vdb_tool
import json, sys
res, vt, mx, vd, version = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
runs = [[float(x) for x in a.split()] for a in sys.argv[6:9]]
spread = lambda r, m: 100.0 * (max(r) - min(r)) / m
print(json.dumps({
  "preset": sys.argv[9],
  "settings": {"mesh": "bun_zipper.ply", "resolution": res, "repetitions": 3},
  "peers": [{"name": "vdb_tool", "version": version,
             "command": "vdb_tool -read bun_zipper.ply -mesh2ls d=%d -write x.vdb" % res}],
  "tables": [{"name": "whole_process", "caption": "whole-process wall clock, median of 3",
              "columns": ["command", "seconds", "spread_pct", "speedup"],
              "rows": [["vdb_tool -mesh2ls d=%d -write x.vdb" % res, vt, spread(runs[0], vt), 1.0],
                       ["vdbvox convert --res %d x.mxo" % res, mx, spread(runs[1], mx), vt / mx],
                       ["vdbvox convert --res %d x.vdb" % res, vd, spread(runs[2], vd), vt / vd]]}]}))
PY
