#!/usr/bin/env python3
"""bench_python.py — the Python module's overhead over the C++ core (issue 20).

    bench_python.sh PYTHON DATA_DIR [--quick]     (runs this file with PYTHON)

Each case runs the same work twice in one process: timed by the C++ core
itself (the stage timers the call reports: load_ms + voxelize_ms +
build_ms for a voxelization; call_ms, the C++ render call with its settings
and frame buffer, for a render) and timed around the Python call
(time.perf_counter), which adds everything the binding does — argument
conversion, array reading (voxelize from arrays copies them into the mesh),
releasing the GIL, the thread limit, building the result arrays.  Overhead = wall / core - 1, the minimum of 5
runs of each; the target is <= 5% (bunny at 512^3, 1080p render; --quick:
128^3 and 480x270).  Prints the table on stderr and the JSON record on
stdout, which bench_python.sh hands to bench_common.sh's bench_record.
"""
import json
import os
import sys
import time

import vdbvox


def log(text):
    print(text, file=sys.stderr)


def emit(record):
    """The record for bench_common.sh's bench_record (which adds machine and date), on stdout."""
    print(json.dumps(record))


def best(run, repetitions=5):
    """min over runs of (wall_ms, core_ms)."""
    samples = []
    for _ in range(repetitions):
        start = time.perf_counter()
        core = run()
        samples.append(((time.perf_counter() - start) * 1000.0, core))
    return min(s[0] for s in samples), min(s[1] for s in samples)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    preset = "quick" if quick else "full"
    data = args[0] if args else os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data")
    bunny = os.path.join(data, "meshes", "stanford", "bunny", "bun_zipper.ply")
    res, width, height = (128, 480, 270) if quick else (512, 1920, 1080)
    threads = 2
    if not os.path.exists(bunny):
        log(f"bench_python: skipped: {bunny} is absent")
        emit({"preset": preset, "skipped": [{"what": "bench_python", "why": f"{bunny} is absent"}], "tables": []})
        return 0
    vertices, faces = vdbvox.read_mesh(bunny)

    def from_file():
        v = vdbvox.voxelize_file(bunny, res=res, threads=threads)
        s = v.stages
        return s["load_ms"] + s["voxelize_ms"] + s["build_ms"]

    def from_arrays():
        v = vdbvox.voxelize(vertices, faces, res=res, threads=threads)
        s = v.stages
        return s["voxelize_ms"] + s["build_ms"]

    volume = vdbvox.voxelize_file(bunny, res=res, threads=threads)

    def render():
        image, stats = vdbvox.render(volume, width, height, shadows=True, threads=threads)
        assert image.shape == (height, width, 4)
        return stats["call_ms"]

    rows = []
    for name, run in [(f"voxelize_file bunny {res}^3", from_file), (f"voxelize arrays bunny {res}^3", from_arrays),
                      (f"render bunny {width}x{height} shadows", render)]:
        run()  # warm up
        wall, core = best(run)
        rows.append([name, wall, core, wall / core - 1.0])
    log(f"Python overhead over the C++ core, {threads} threads, min of 5")
    log(f"{'case':40s} {'python_ms':>10s} {'core_ms':>10s} {'overhead':>9s}")
    for name, wall, core, over in rows:
        log(f"{name:40s} {wall:10.1f} {core:10.1f} {over * 100:8.2f}%")
    worst = max(r[3] for r in rows)
    log("target: Python overhead <= 5% of the C++ core: " + ("met" if worst <= 0.05 else "NOT MET (%.1f%%)" % (worst * 100)))
    emit({"preset": preset, "settings": {"resolution": res, "image": [width, height], "threads": threads,
                                                 "repetitions": 5},
                  "tables": [{"name": "overhead", "caption": "Python call vs the C++ core's own timers, min of 5",
                              "columns": ["case", "python_ms", "core_ms", "overhead"], "rows": rows}],
                  "peers": []})
    return 0


if __name__ == "__main__":
    sys.exit(main())
