#!/usr/bin/env python3
"""test_bench_report.py — scripts/bench_report.py on records whose figures we
choose: the headline targets must read met / NOT MET / not measured from the
numbers (never from a hard-coded verdict), a GPU record must fill E4, and a
skipped benchmark must be reported with its reason.  (ctest: bench_report_selftest)
"""
import json
import os
import subprocess
import sys
import tempfile

REPORT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "bench_report.py")
MACHINE = {"cpu": "Test CPU", "hardware_threads": 2, "memory_bytes": 8 << 30}


def record(name, tables, settings=None, skipped=None):
    return {"benchmark": name, "preset": "full", "date": "2026-01-02T03:04:05Z", "machine": MACHINE,
            "settings": settings or {}, "skipped": skipped or [], "tables": tables}


def bunny(octree_512_render, octree_1024_build):
    cols = ["res", "voxels", "voxelize_ms", "backend", "build_ms", "build_spread_pct", "memory_bytes",
            "bytes_per_voxel", "render_ms", "render_spread_pct", "shadows_ms"]
    rows = []
    for res, vox in ((256, 200000), (512, 900000), (1024, 3600000)):
        rows.append([res, vox, 40.0 * res / 256, "octree", 20.0 if res == 512 else octree_1024_build, 5.0, vox * 6,
                     6.0, octree_512_render, 3.0, 2.0 * octree_512_render if res == 512 else None])
        rows.append([res, vox, 40.0 * res / 256, "vdb", 30.0, 5.0, vox * 36, 36.0, 300.0, 3.0, None])
    return record("bench_bunny", [{"name": "resolution", "caption": "", "columns": cols, "rows": rows}],
                  {"triangles": 69451, "image": "1920x1080", "threads": 2, "repetitions": 5})


def grid(octree_ms, embree16_ms, octree_shadows_ms, embree16_shadows_ms, duel=None):
    """duel: (octree, embree16, octree with shadows, embree16 with shadows) ms
    of an interleaved head_to_head table, which the targets must read."""
    cols = ["renderer", "pixels", "size", "threads", "ms", "spread_pct", "mrays_per_s", "efficiency_pct"]
    rows = []
    for renderer, ms in (("octree", octree_ms), ("octree-single", 1.2 * octree_ms), ("embree1", 1.5 * embree16_ms),
                         ("embree16", embree16_ms)):
        for threads in (1, 2):
            t = ms * (3 - threads)
            rows.append([renderer, 2073600, "1920x1080", threads, t, 5.0, 2073600 / (t * 1e3), 100.0])
    mcols = ["renderer", "mode", "threads", "ms", "spread_pct", "mrays_per_s", "efficiency_pct"]
    mrows = []
    for renderer, first, shadows in (("octree", octree_ms, octree_shadows_ms),
                                     ("embree16", embree16_ms, embree16_shadows_ms)):
        for mode, ms in (("first", first), ("first+shadows", shadows)):
            for threads in (1, 2):
                t = ms * (3 - threads)
                mrows.append([renderer, mode, threads, t, 5.0, 2073600 / (t * 1e3), 100.0])
    tables = [{"name": "pixels_threads", "caption": "", "columns": cols, "rows": rows},
              {"name": "modes", "caption": "", "columns": mcols, "rows": mrows}]
    if duel:
        o, e, os_, es = duel
        dcols = ["renderer", "mode", "threads", "ms", "spread_pct", "rounds"]
        drows = [["octree", "first", 2, o, 4.0, 9], ["octree-single", "first", 2, 1.3 * o, 4.0, 9],
                 ["embree1", "first", 2, 1.4 * e, 4.0, 9], ["embree16", "first", 2, e, 4.0, 9],
                 ["octree", "first+shadows", 2, os_, 4.0, 9], ["embree16", "first+shadows", 2, es, 4.0, 9]]
        tables.append({"name": "head_to_head", "caption": "octree against Embree at 1920x1080, 2 threads, frames "
                       "interleaved (one of each per round)", "columns": dcols, "rows": drows})
    return record("bench_grid", tables,
                  {"mesh": "bun_zipper.ply", "resolution": 512, "repetitions": 3})


def big(load_4096_ms, stream_peak_4096, auto_8192_ms=100.0, lucy_peak_8192=1500 << 20):
    cols = ["resolution", "convert_s", "voxels", "mxo_bytes", "peak_rss_bytes", "load_mapped_ms", "load_read_ms",
            "refused", "stream_convert_s", "stream_peak_rss_bytes", "render_full", "render_lod_auto"]
    mb = 1 << 20

    def frame(ms, depth=None):
        return {"render_ms": ms, "lod_depth": depth, "acceleration_ms": 5.0, "skip_grid_bytes": 2 * mb,
                "skip_grid_cube": 32, "start_depth_bytes": mb, "mean_steps_per_ray": 2.0}
    rows = [[512, 0.3, 900000, 5 * mb, 70 * mb, 5.0, 10.0, None, 0.3, 70 * mb, frame(80.0), frame(80.0)],
            [1024, 1.0, 4000000, 20 * mb, 140 * mb, 10.0, 30.0, None, 1.0, 140 * mb, None, None],
            [4096, 10.0, 60000000, 360 * mb, 2900 * mb, load_4096_ms, 600.0, None, 15.0, stream_peak_4096, None,
             None],
            [8192, 80.0, 240000000, 1400 * mb, 5400 * mb, 500.0, 2000.0, None, 80.0, 5400 * mb, frame(400.0),
             frame(auto_8192_ms, 10)],
            [16384, None, None, None, None, None, None, "would need 24.7 GiB", None, None, None, None]]
    vcols = ["resolution", "convert_s", "peak_rss_bytes", "vdb_bytes", "refused", "vdb_tool_s",
             "vdb_tool_peak_rss_bytes", "vdb_tool_bytes"]
    vrows = [[1024, 2.0, 600 * mb, 30 * mb, None, 10.0, 700 * mb, 60 * mb],
             [8192, None, None, None, "would need 20.7 GiB", None, None, None]]
    lcols = ["resolution", "convert_s", "voxels", "mxo_bytes", "peak_rss_bytes", "refused"]
    lrows = [[1024, 1.0, 2000000, 12 * mb, 100 * mb, None],
             [4096, 8.0, 32000000, 200 * mb, 500 * mb, None],
             [8192, 40.0, 128000000, 800 * mb, lucy_peak_8192, None],
             [16384, None, None, None, None, "would need 30.1 GiB"]]
    return record("bench_big", [{"name": "big", "caption": "", "columns": cols, "rows": rows},
                                {"name": "vdb", "caption": "", "columns": vcols, "rows": vrows},
                                {"name": "lucy", "caption": "", "columns": lcols, "rows": lrows}],
                  {"threads": 2, "repetitions": 3, "biggest": 4096})


def shadows(block4_ms):
    cols = ["renderer", "ms", "speedup", "mean_error", "psnr_db"]
    rows = [["vdb_render (diffuse, shadowstep 3)", 2400.0, 1.0, None, None],
            ["vdbvox accumulate --shadows (exact)", 2000.0, 1.2, 0.0, None],
            ["vdbvox --shadows --shadow-block 2", 800.0, 3.0, 0.0009, 44.8],
            ["vdbvox --shadows --shadow-block 4", block4_ms, 2400.0 / block4_ms, 0.0019, 38.1],
            ["vdbvox accumulate, no shadows", 200.0, 12.0, None, None]]
    return record("bench_vdb_shadows", [{"name": "shadows", "caption": "", "columns": cols, "rows": rows}],
                  {"volume": "cortex_smoke.vdb", "image": "800x600", "threads": 2, "repetitions": 3})


def run(records):
    with tempfile.TemporaryDirectory() as d:
        for r in records:
            with open(os.path.join(d, r["benchmark"] + ".json"), "w") as f:
                json.dump(r, f)
        out = os.path.join(d, "report", "BENCHMARKS.md")
        subprocess.run([sys.executable, REPORT, d, "--out", out], check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            text = f.read()
        assert os.path.exists(os.path.join(d, "csv", "bench_bunny_resolution.csv")), "no CSV written"
        return text


def expect(text, line):
    if line not in text:
        sys.exit(f"missing from the report: {line!r}\n---\n{text}")


def main():
    gpu = record("bench_gpu", [{"name": "cpu_cuda", "caption": "", "columns": ["backend", "pixels", "cpu_ms", "cuda_ms",
                                                                                 "speedup", "grays_per_s", "upload_ms"],
                                "rows": [["octree", 2073600, 150.0, 5.0, 30.0, 0.41, 2.0]]}],
                 {"gpu": "Test GPU", "cpu_threads": 2, "scene": "torus", "resolution": 512})
    skipped = record("bench_grid", [], skipped=[{"what": "bench_grid", "why": "bun_zipper.ply is not present"}])

    text = run([bunny(140.0, 120.0), gpu, skipped])
    expect(text, "| 6 renderer | octree first hit 512^3 1080p 2 threads <= 150 ms | 140.0 ms | met |")
    expect(text, "| 5 octree | build at 1024^3 <= 150 ms | 120.0 ms | met |")
    expect(text, "| 6 renderer | shadows <= 2.5x first hit | 2.00x | met |")
    expect(text, "| 7 CUDA | CUDA renders measured on a GPU | up to 30.0x the CPU | measured |")
    expect(text, "| octree | 2,073,600 | 150.0 | 5.00 | 30.0x |")
    expect(text, "**Not measured**: bench_grid skipped — bun_zipper.ply is not present.")
    expect(text, "| 3 voxelizer | solid voxelize armadillo 512^3 <= 200 ms | not measured | not measured |")

    # The octree against Embree's packets, without and with shadow rays (2 threads).
    text = run([bunny(140.0, 120.0), grid(40.0, 42.0, 90.0, 60.0)])
    expect(text, "(Embree 16-wide packets, bunny 1080p) | octree 40.00 vs 42.00 ms (1.05x faster) | met |")
    expect(text, "(Embree 16-wide packets with shadows, bunny 1080p) | octree 90.00 vs 60.00 ms (1.50x slower) | **NOT MET** |")
    text = run([bunny(140.0, 120.0), grid(45.0, 42.0, 55.0, 60.0)])
    expect(text, "(Embree 16-wide packets, bunny 1080p) | octree 45.00 vs 42.00 ms (1.07x slower) | **NOT MET** |")
    expect(text, "(Embree 16-wide packets with shadows, bunny 1080p) | octree 55.00 vs 60.00 ms (1.09x faster) | met |")
    # An interleaved head-to-head table wins over the tables measured one
    # renderer after another, whatever those say.
    text = run([bunny(140.0, 120.0), grid(40.0, 42.0, 90.0, 60.0, duel=(50.0, 40.0, 57.0, 60.0))])
    expect(text, "(Embree 16-wide packets, bunny 1080p) | octree 50.00 vs 40.00 ms (1.25x slower) "
           "(interleaved, median of 9) | **NOT MET** |")
    expect(text, "(Embree 16-wide packets with shadows, bunny 1080p) | octree 57.00 vs 60.00 ms (1.05x faster) "
           "(interleaved, median of 9) | met |")
    expect(text, "no slower than single rays (bunny 1080p) | 50.00 vs 65.00 ms (1.30x) (interleaved, median of 9) "
           "| met |")
    expect(text, "| embree16 | first+shadows | 2 | 60.00 | 4% | 0.95x |")

    text = run([bunny(160.0, 170.0)])
    expect(text, "| 6 renderer | octree first hit 512^3 1080p 2 threads <= 150 ms | 160.0 ms | **NOT MET** |")
    expect(text, "| 5 octree | build at 1024^3 <= 150 ms | 170.0 ms | **NOT MET** |")
    expect(text, "| 7 CUDA | CUDA renders measured on a GPU | not measured: bench_gpu did not run | not measured |")
    # Big scenes: load time, the streamed peak against 2x the file + 256 MiB
    # (976 MiB for a 360 MiB file), time per voxel 8192 vs 1024 (1.33x).
    text = run([bunny(140.0, 120.0), big(150.0, 900 << 20)])
    expect(text, "| 23 big scenes | load of the 4096^3 bunny .mxo <= 0.2 s (memory-mapped, page cache warm) | 0.150 s")
    expect(text, "(bunny 4096^3, 2 threads, --stream) | 900 MiB for a 360 MiB file (2.5x the file; default path: 2,900 MiB) | met |")
    expect(text, "(bunny into .mxo, 2 threads) | 1.33x (333 vs 250 ns per voxel; 8192^3 streams) | **NOT MET** |")
    expect(text, "- 16384^3: would need 24.7 GiB")
    # The vdb backend beside vdb_tool: 600 MiB peak for a 30 MiB file (bound 316 MiB).
    expect(text, "| 1024^3 | 2.00 | 30.0 | 600 | 1.90 | 10.00 | 60.0 | 700 |")
    expect(text, "- vdb at 8192^3: would need 20.7 GiB")
    # --lod auto at 8192^3 against the 512^3 frame at full depth (80 ms).
    expect(text, "(2 threads) | 1.25x (100.0 ms at depth 10 vs 80.00 ms; full depth 400.0 ms) | met |")
    expect(text, "| 8192^3 | 400.0 | 2.00 MiB skip grid of 32^3 cells | 10 | 100.0 | 2.00 / 2.00 |")
    # Lucy: 1,500 MiB peak for an 800 MiB file (bound 1,856 MiB); 8192 vs 1024: 312.5 vs 500 ns per voxel.
    expect(text, "(Lucy, worst of 4096^3 and up, 2 threads) | 0.81x at 8192^3 (1,500 MiB for a 800 MiB file) | met |")
    expect(text, "(Lucy into .mxo, 2 threads) | 0.63x (312 vs 500 ns per voxel) | met |")
    expect(text, "| 8192^3 | 40.00 | 128,000,000 | 312 | 800.0 | 1,500 | 0.81 |")
    expect(text, "- Lucy at 16384^3: would need 30.1 GiB")
    text = run([bunny(140.0, 120.0), big(250.0, 1500 << 20, auto_8192_ms=200.0, lucy_peak_8192=2000 << 20)])
    expect(text, "(Lucy, worst of 4096^3 and up, 2 threads) | 1.08x at 8192^3 (2,000 MiB for a 800 MiB file) | **NOT MET** |")
    expect(text, "(2 threads) | 2.50x (200.0 ms at depth 10 vs 80.00 ms; full depth 400.0 ms) | **NOT MET** |")
    expect(text, "| 0.250 s (read into memory: 0.600 s) | **NOT MET** |")
    expect(text, "1,500 MiB for a 360 MiB file (4.2x the file; default path: 2,900 MiB) | **NOT MET** |")
    # Volume shadows: each block's speed-up beside its measured error.
    text = run([bunny(140.0, 120.0), shadows(400.0)])
    expect(text, "(--shadows --shadow-block 4, cortex_smoke 800x600) | 6.00x (400.0 vs 2,400.0 ms; 38.1 dB, mean "
                 "error 0.0019 against the exact light) | met |")
    expect(text, "| vdbvox --shadows --shadow-block 2 | 800.0 | 3.00x | 0.0009 | 44.8 dB |")
    text = run([bunny(140.0, 120.0), shadows(600.0)])
    expect(text, "(--shadows --shadow-block 4, cortex_smoke 800x600) | 4.00x (600.0 vs 2,400.0 ms; 38.1 dB, mean "
                 "error 0.0019 against the exact light) | **NOT MET** |")
    print("bench_report self-test: passed")


if __name__ == "__main__":
    main()
