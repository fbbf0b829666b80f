#!/usr/bin/env bash
# bench_big.sh — big scenes (issue 23, E2 extended): the Stanford bunny
# converted into .mxo at growing resolutions, with the conversion's peak RSS
# beside the file's size, the load of the file memory-mapped (the default)
# against read into memory (VDBVOX_MMAP=0), and a 1080p first-hit render of
# each file at full depth and with --lod auto.
#
# Rows per resolution (full: 512 to 16384; quick: 256, 512): convert time
# and peak RSS (the kernel's ru_maxrss of the child, via getrusage in
# Python) for the default path and for --stream, voxels, .mxo bytes, peak
# RSS / (2 x file + 256 MB) (target <= 1), load_ms (median of 3, page cache
# warm: the file was just written) for mapped and read loads, and render_ms
# (best of 2) with the level --lod auto chose and the acceleration's size.
# Targets (issue 23): load of the 4096^3 .mxo <= 0.2 s; peak RSS <= 2x the
# .mxo + 256 MB; time per voxel at 8192^3 within 1.3x of 1024^3; 1080p first
# hit of 8192^3 with --lod auto <= 2x the 512^3 time.
# Then the vdb backend at the same sizes (into .vdb) beside vdb_tool
# -mesh2ls (OpenVDB's own mesh-to-volume, up to 4096^3): time, peak RSS and
# file bytes, until the first size the budget refuses.
# Then Lucy into .mxo (1024, 4096, 8192, 16384; quick: 256): time, voxels,
# bytes and peak RSS, for the same bound and time-per-voxel targets.
# Resolutions the memory budget refuses are reported as refused, with the
# tool's sentence.  Usage: bench_big.sh VDBVOX_BINARY SHARED_DATA_DIR [--quick]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bench_common.sh"
bench_args "$@"
bunny="$data/meshes/stanford/bunny/bun_zipper.ply"
[ -f "$bunny" ] || bench_skip bench_big "$bunny is not present"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
resolutions=(512 1024 2048 4096 8192 16384)
[ "$preset" = quick ] && resolutions=(256 512)

# One command's wall time and peak RSS (the kernel's ru_maxrss of the child,
# KiB on Linux), the size of the file it wrote, and its last stderr line.
measure() { # OUT CMD...: "rc<TAB>seconds<TAB>peak bytes<TAB>file bytes<TAB>last stderr line"
  python3 - "$@" <<'PY'
import os, resource, subprocess, sys, time
out, cmd = sys.argv[1], sys.argv[2:]
t0 = time.perf_counter()
p = subprocess.run(cmd, capture_output=True, text=True)
s = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
err = (p.stderr.strip() or p.stdout.strip()).splitlines()
size = os.path.getsize(out) if p.returncode == 0 and os.path.exists(out) else 0
print(p.returncode, "%.3f" % s, rss, size, (err[-1] if err else "").replace("\t", " "), sep="\t")
PY
}

rows=()
printf "%-6s %10s %12s %12s %12s %8s %10s %10s %10s %10s %10s %10s\n" res convert_s voxels mxo_MB peak_MB "rss/bnd" map_ms read_ms stream_s stream_MB full_ms auto_ms
for r in "${resolutions[@]}"; do
  out="$work/b$r.mxo"
  convert() { # EXTRA_FLAG: "rc<TAB>seconds<TAB>peak bytes<TAB>last stderr line"
    measure "$out" "$vdbvox" convert "$bunny" "$out" --res "$r" --threads 2 "$@" | cut -f1-3,5
  }
  # Streamed first (its file is rewritten by the default run below).
  IFS=$'\t' read -r src ssecs srss swhy <<< "$(convert --stream)"
  [ "$src" = 0 ] || { ssecs=null; srss=null; }
  IFS=$'\t' read -r rc secs rss why <<< "$(convert)"
  if [ "$rc" != 0 ]; then
    echo "$r: refused or failed: $why"
    rows+=("[$r, null, null, null, null, null, null, $(python3 -c 'import json,sys; print(json.dumps(sys.argv[1]))' "$why"), $ssecs, $srss, null, null]")
    continue
  fi
  voxels=$("$vdbvox" info "$out" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['active_voxels'])")
  bytes=$(stat -c %s "$out")
  load() { # MODE: median load_ms of 3
    local t=()
    for i in 1 2 3; do
      t+=("$(VDBVOX_MMAP=$1 "$vdbvox" info "$out" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['load_ms'])")")
    done
    median "${t[@]}"
  }
  map_ms=$(load 1); read_ms=$(load 0)
  render() { # LOD ("" = full depth): JSON of the best of 2 renders' figures
    python3 - "$vdbvox" "$out" "$work/frame" "$@" <<'PY'
import json, subprocess, sys
vdbvox, path, frame = sys.argv[1:4]
best = None
for _ in range(2):
    subprocess.run([vdbvox, "render", path, "-o", frame + ".png", "--size", "1920x1080", "--threads", "2",
                    "--stats-json", frame + ".json"] + sys.argv[4:], check=True, capture_output=True)
    r = json.load(open(frame + ".json"))["render"]
    if best is None or r["render_ms"] < best["render_ms"]:
        best = r
print(json.dumps({k: best.get(k) for k in ("render_ms", "lod_depth", "acceleration_ms", "skip_grid_bytes",
                                            "skip_grid_cube", "start_depth_bytes", "mean_steps_per_ray")}))
PY
  }
  full=$(render); auto=$(render --lod auto)
  bound=$(python3 -c "print($rss / (2 * $bytes + 256 * 2**20))")
  ms() { python3 -c "import json,sys; print('%.1f' % json.loads(sys.argv[1])['render_ms'])" "$1"; }
  printf "%-6s %10s %12s %12.1f %12.1f %8.2f %10.1f %10.1f %10s %10s %10s %10s\n" "$r" "$secs" "$voxels" \
    "$(python3 -c "print($bytes / 1e6)")" "$(python3 -c "print($rss / 1e6)")" "$bound" "$map_ms" "$read_ms" \
    "$ssecs" "$(python3 -c "print('%.1f' % ($srss / 1e6) if '$srss' != 'null' else '-')")" "$(ms "$full")" "$(ms "$auto")"
  rows+=("[$r, $secs, $voxels, $bytes, $rss, $map_ms, $read_ms, null, $ssecs, $srss, $full, $auto]")
  rm -f "$out"
done

# The vdb backend at the same sizes (.vdb: float density + Vec3s Cd grids),
# beside OpenVDB's own mesh-to-volume (vdb_tool -mesh2ls d=RES: a narrow-band
# level set, the peer's streaming build), until the first size either
# refuses or fails; vdb_tool stops at 4096^3 (minutes and many GB beyond).
vdb_rows=()
have_vdb_tool=$(command -v vdb_tool >/dev/null && echo 1 || echo 0)
printf "%-6s %10s %10s %10s %12s %10s %10s\n" res vdb_s vdb_MB vdb_peak vdb_tool_s tool_MB tool_peak
for r in "${resolutions[@]}"; do
  IFS=$'\t' read -r rc secs rss bytes why <<< "$(measure "$work/b$r.vdb" "$vdbvox" convert "$bunny" "$work/b$r.vdb" --res "$r" --threads 2)"
  if [ "$rc" != 0 ]; then
    echo "$r: vdb refused or failed: $why"
    vdb_rows+=("[$r, null, null, null, $(python3 -c 'import json,sys; print(json.dumps(sys.argv[1]))' "$why"), null, null, null]")
    break
  fi
  rm -f "$work/b$r.vdb"
  tsecs=null; trss=null; tbytes=null
  if [ "$have_vdb_tool" = 1 ] && [ "$r" -le 4096 ]; then
    IFS=$'\t' read -r trc tsecs trss tbytes twhy <<< "$(measure "$work/vt$r.vdb" vdb_tool -read "$bunny" -mesh2ls d="$r" -write "$work/vt$r.vdb")"
    [ "$trc" = 0 ] || { echo "$r: vdb_tool failed: $twhy"; tsecs=null; trss=null; tbytes=null; }
    rm -f "$work/vt$r.vdb"
  fi
  printf "%-6s %10s %10s %10s %12s %10s %10s\n" "$r" "$secs" "$(python3 -c "print('%.1f' % ($bytes / 1e6))")" \
    "$(python3 -c "print('%.1f' % ($rss / 1e6))")" "$tsecs" "$tbytes" "$trss"
  vdb_rows+=("[$r, $secs, $rss, $bytes, null, $tsecs, $trss, $tbytes]")
done

# Lucy (../shared/data's VTK decimation, ~100k triangles, watertight) into
# .mxo by the default path: the second mesh of the issue's table, for the
# peak-RSS bound and the time per voxel (load and render depend on the file's
# size, which the bunny's rows already cover).
lucy="$data/meshes/stanford/lucy/vtkdata_lucy.ply"
lucy_rows=()
lucy_resolutions=(1024 4096 8192 16384)
[ "$preset" = quick ] && lucy_resolutions=(256)
if [ -f "$lucy" ]; then
  printf "%-6s %10s %12s %12s %12s %8s  (Lucy)\n" res convert_s voxels mxo_MB peak_MB "rss/bnd"
  for r in "${lucy_resolutions[@]}"; do
    out="$work/l$r.mxo"
    IFS=$'\t' read -r rc secs rss bytes why <<< "$(measure "$out" "$vdbvox" convert "$lucy" "$out" --res "$r" --threads 2)"
    if [ "$rc" != 0 ]; then
      echo "$r: Lucy refused or failed: $why"
      lucy_rows+=("[$r, null, null, null, null, $(python3 -c 'import json,sys; print(json.dumps(sys.argv[1]))' "$why")]")
      continue
    fi
    voxels=$("$vdbvox" info "$out" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['volume']['active_voxels'])")
    printf "%-6s %10s %12s %12.1f %12.1f %8.2f\n" "$r" "$secs" "$voxels" "$(python3 -c "print($bytes / 1e6)")" \
      "$(python3 -c "print($rss / 1e6)")" "$(python3 -c "print($rss / (2 * $bytes + 256 * 2**20))")"
    lucy_rows+=("[$r, $secs, $voxels, $bytes, $rss, null]")
    rm -f "$out"
  done
else
  echo "Lucy rows skipped: $lucy is not present"
fi

biggest=$([ "$preset" = quick ] && echo 512 || echo 4096)
python3 - "$preset" "$biggest" "${#rows[@]}" "${#vdb_rows[@]}" "${rows[@]}" "${vdb_rows[@]}" "${lucy_rows[@]}" <<'PY' | bench_record bench_big
import json, sys
preset, biggest, n, nv = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
rows = [json.loads(r) for r in sys.argv[5:5 + n]]
vdb_rows = [json.loads(r) for r in sys.argv[5 + n:5 + n + nv]]
lucy_rows = [json.loads(r) for r in sys.argv[5 + n + nv:]]
for r in rows:
    if r[0] == biggest and r[5] is not None:
        print("target: load of the %d^3 .mxo <= 0.2 s: %s (%.1f ms mapped)" % (biggest, "met" if r[5] <= 200 else "NOT MET", r[5]), file=sys.stderr)
record = {"preset": preset, "settings": {"threads": 2, "repetitions": 3, "mesh": "bun_zipper.ply", "biggest": biggest},
          "tables": [{"name": "big", "caption": "bun_zipper into .mxo by resolution",
                      "columns": ["resolution", "convert_s", "voxels", "mxo_bytes", "peak_rss_bytes", "load_mapped_ms",
                                  "load_read_ms", "refused", "stream_convert_s", "stream_peak_rss_bytes",
                                  "render_full", "render_lod_auto"],
                      "rows": rows},
                     {"name": "vdb", "caption": "bun_zipper into .vdb (vdb backend) beside vdb_tool -mesh2ls",
                      "columns": ["resolution", "convert_s", "peak_rss_bytes", "vdb_bytes", "refused",
                                  "vdb_tool_s", "vdb_tool_peak_rss_bytes", "vdb_tool_bytes"],
                      "rows": vdb_rows},
                     {"name": "lucy", "caption": "vtkdata_lucy.ply into .mxo by resolution (default path)",
                      "columns": ["resolution", "convert_s", "voxels", "mxo_bytes", "peak_rss_bytes", "refused"],
                      "rows": lucy_rows}],
          "peers": [{"name": "vdb_tool -mesh2ls"}], "skipped": []}
print(json.dumps(record))
PY
