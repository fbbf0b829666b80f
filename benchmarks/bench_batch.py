#!/usr/bin/env python3
"""bench_batch.py — jobs per second of one 50-mesh manifest (issue 21).

    bench_batch.sh PYTHON VDBVOX DATA_DIR [--quick]   (runs this file with PYTHON)

The same manifest (50 meshes spread over ../shared/data, Thingi10K's problem
meshes among them; 256^3, --quick 64^3) run four ways, each into an empty
folder so that nothing is skipped:
  - sequential, one thread:   vdbvox batch --jobs 1 --threads 1 (the unit of work)
  - sequential, all threads:  vdbvox batch --jobs 1
  - 2 jobs at once:           vdbvox batch --jobs 2 (1 thread each)
  - Ray, local, 2 CPUs:       vdbvox.batch.run(ray=True), 1 CPU per task,
                              the cluster started beforehand (its start-up is
                              reported on its own)
Scaling efficiency at 2 workers = rate(2 workers) / (2 x rate(sequential, one
thread)); the target is >= 85%.  Ray's per-task overhead is measured with
empty tasks (the same 1 CPU per task): the wall time per task on the 2 CPUs,
times 2, is the CPU time a task costs beyond its work.  Median of 5 runs
(--quick: 2, and 300 empty tasks rather than 1000: it runs in the default tests).
Prints the table on stderr and the JSON record on stdout, which
bench_batch.sh hands to bench_common.sh's bench_record.
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def log(text):
    print(text, file=sys.stderr)


def meshes(data, count=50):
    root = os.path.join(data, "meshes")
    found = []
    for folder, _, files in os.walk(root):
        for name in files:
            path = os.path.join(folder, name)
            if name.endswith((".obj", ".ply", ".off", ".stl")) and os.path.getsize(path) < 8_000_000:
                found.append(path)
    found.sort()
    return [found[i * len(found) // count] for i in range(count)] if len(found) >= count else []


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    preset = "quick" if quick else "full"
    vdbvox_exe, data = args[0], args[1]
    res = 64 if quick else 256
    repetitions = 2 if quick else 5  # the quick preset runs in the default test suite
    inputs = meshes(data)
    if not inputs:
        log(f"bench_batch: skipped: fewer than 50 meshes in {data}/meshes")
        print(json.dumps({"preset": preset, "skipped": [{"what": "bench_batch", "why": "fewer than 50 meshes"}],
                          "tables": []}))
        return 0
    work = tempfile.mkdtemp(prefix="bench_batch_")

    def write_manifest(resolution):
        path = os.path.join(work, f"jobs{resolution}.jsonl")
        with open(path, "w") as f:
            for i, mesh in enumerate(inputs):
                f.write(json.dumps({"input": mesh, "output": f"out/{i}.binvox", "res": resolution}) + "\n")
        return path

    manifest = write_manifest(res)

    def fresh():
        shutil.rmtree(os.path.join(work, "out"), ignore_errors=True)

    def cli(*flags, jobs_file=manifest):
        fresh()
        start = time.perf_counter()
        proc = subprocess.run([vdbvox_exe, "batch", "--manifest", jobs_file, *flags], capture_output=True, text=True)
        wall = time.perf_counter() - start
        summary = json.loads(proc.stdout.strip().splitlines()[-1])
        return wall, summary

    rows, summaries = [], {}

    def measure(name, workers, run):
        walls = []
        for _ in range(repetitions):
            wall, summary = run()
            walls.append(wall)
            summaries[name] = summary
        wall = statistics.median(walls)
        rows.append([name, workers, len(inputs), wall, len(inputs) / wall])

    measure("sequential, 1 thread", 1, lambda: cli("--jobs", "1", "--threads", "1"))
    measure("sequential, all threads", 1, lambda: cli("--jobs", "1"))
    measure("vdbvox batch --jobs 2", 2, lambda: cli("--jobs", "2"))

    # The cost of one job (one thread) at the grid sizes datasets use, for the projection.
    costs = []
    for resolution in sorted({32, 64, res}):
        jobs_file = write_manifest(resolution)
        walls = [cli("--jobs", "1", "--threads", "1", jobs_file=jobs_file)[0] for _ in range(repetitions)]
        costs.append([resolution, statistics.median(walls) / len(inputs) * 1000.0])

    ray_settings = {}
    try:
        import ray

        import vdbvox.batch

        start = time.perf_counter()
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, object_store_memory=100 * 1024 * 1024)
        ray_settings["ray_start_s"] = time.perf_counter() - start
        ray_settings["ray_version"] = ray.__version__

        @ray.remote(num_cpus=1)
        def empty():
            return None

        ray.get([empty.remote() for _ in range(50)])  # the workers up
        tasks = 300 if quick else 1000
        start = time.perf_counter()
        ray.get([empty.remote() for _ in range(tasks)])
        ray_settings["ray_task_overhead_ms"] = (time.perf_counter() - start) * 2 / tasks * 1000.0

        def on_ray():
            fresh()
            begin = time.perf_counter()
            result = vdbvox.batch.run(manifest, ray=True, num_cpus=1)
            return time.perf_counter() - begin, result.summary

        measure("Ray local, 2 CPUs", 2, on_ray)
        ray.shutdown()
    except ImportError as e:
        ray_settings["ray_skipped"] = f"Ray is not installed ({e})"
    shutil.rmtree(work, ignore_errors=True)

    base = rows[0][4]
    for row in rows:
        row.append(row[4] / (row[1] * base))  # efficiency against the one-thread unit
    failed = summaries["sequential, 1 thread"]["failed"]
    unit_ms = rows[0][3] / len(inputs) * 1000.0
    log(f"50-mesh manifest at {res}^3 ({failed} meshes fail cleanly), median of {repetitions}")
    log("job cost, one thread: " + ", ".join(f"{r}^3 {ms:.1f} ms" for r, ms in costs))
    log(f"{'runner':28s} {'workers':>7s} {'wall_s':>8s} {'jobs/s':>8s} {'efficiency':>10s}")
    for name, workers, _, wall, rate, eff in rows:
        log(f"{name:28s} {workers:7d} {wall:8.2f} {rate:8.1f} {eff * 100:9.1f}%")
    if "ray_task_overhead_ms" in ray_settings:
        log(f"Ray: start {ray_settings['ray_start_s']:.1f} s, {ray_settings['ray_task_overhead_ms']:.2f} ms CPU per "
            f"empty task; the mean job costs {unit_ms:.1f} ms on one thread")
    two = [r for r in rows if r[1] == 2]
    for name, _, _, _, _, eff in two:
        log(f"target: {name}: scaling efficiency at 2 workers >= 85%: " +
            ("met" if eff >= 0.85 else "NOT MET (%.1f%%)" % (eff * 100)))
    print(json.dumps({
        "preset": preset,
        "settings": {"resolution": res, "meshes": len(inputs), "failing_meshes": failed,
                     "repetitions": repetitions, "mean_job_ms_one_thread": unit_ms, **ray_settings},
        "tables": [{"name": "rates", "caption": f"one 50-mesh manifest, median of {repetitions}",
                    "columns": ["runner", "workers", "jobs", "wall_s", "jobs_per_s", "efficiency"], "rows": rows},
                   {"name": "job_cost", "caption": "mean wall ms per job, one thread, process start included",
                    "columns": ["res", "job_ms"], "rows": costs}],
        "peers": []}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
