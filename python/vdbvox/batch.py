"""vdbvox.batch — the jobs of `vdbvox batch` run from Python: in this process
on a thread pool, or as Ray tasks on a cluster.

    python -m vdbvox.batch jobs.jsonl                 # this machine, in-process
    python -m vdbvox.batch jobs.jsonl --ray           # a local Ray cluster
    python -m vdbvox.batch jobs.jsonl --ray HOST:6379 # an existing cluster

    import vdbvox.batch
    result = vdbvox.batch.run("jobs.jsonl", ray=True)
    result.summary["ok"], result.exit_code

A job is planned, run, recorded and skipped by the same C++ code as
`vdbvox batch` (vdbvox._vdbvox._batch_plan / _batch_run), so the two share
their outputs, their OUTPUT.vdbvox-job records, their --shard slices and
their JSON lines: a batch started by one is finished by the other.  Each job
is an in-process call with the GIL released — no subprocess per job.

On Ray, a task whose worker dies (a killed process, a lost node) is rerun by
Ray up to `retries` times; a job whose line says it failed for a retryable
reason (memory, interruption) is resubmitted, again up to `retries` times.
Outputs are written to a temporary name and renamed, so a job cut short
writes nothing and a rerun writes the file once.  docs/SCALING.md walks from
one machine to a cluster.
"""
import argparse
import json
import os
import signal
import socket
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field

from . import _vdbvox

EXIT_SOME_FAILED = 3  #: a job failed for good (bad input): rerunning will not help
EXIT_SOME_RETRYABLE = 4  #: every failure may pass on a rerun (memory, interruption, a lost worker)
EXIT_INTERRUPTED = 130

#: Fault injection, for checking a cluster's retries: "MARKER[:SECONDS]" — the
#: first Ray task to create the file MARKER (exclusively: once per shared file
#: system) kills its own worker process SECONDS into its jobs, or as they end
#: if sooner (default 0: at once), so it never returns.
FAULT_KILL_WORKER = "VDBVOX_BATCH_FAULT_KILL_WORKER"

_CONVERT_KEYS = ("res", "voxel_size", "padding", "solid", "thin", "store_normals", "backend", "max_memory")
_TURNTABLE_KEYS = ("prefix", "format", "fps", "gif", "device", "view") + _CONVERT_KEYS


@dataclass
class BatchResult:
    """What a batch did: one line per job in job order (dicts, as on stdout) and the summary."""

    lines: list = field(default_factory=list)
    summary: dict = field(default_factory=dict)

    @property
    def exit_code(self):
        """0, EXIT_SOME_FAILED or EXIT_SOME_RETRYABLE, as `vdbvox batch` exits."""
        failed, retryable = self.summary.get("failed", 0), self.summary.get("retryable", 0)
        if failed == 0:
            return 0
        return EXIT_SOME_RETRYABLE if retryable == failed else EXIT_SOME_FAILED


def request(manifest=None, *, glob=None, output=None, turntable=None, frames=None, shard=None, **options):
    """The batch request (a dict, the C++ planner's JSON) for these arguments; see run()."""
    sources = sum(x is not None for x in (manifest, glob, turntable))
    if sources != 1:
        raise ValueError("give one of manifest, glob= (with output=) or turntable=")
    req = {}
    if turntable is not None:
        unknown = set(options) - set(_TURNTABLE_KEYS)
        if unknown:
            raise TypeError(f"unknown turntable options {sorted(unknown)} (known: {', '.join(_TURNTABLE_KEYS)})")
        spin = {"input": os.fspath(turntable), "output_dir": os.fspath(output) if output is not None else ""}
        if frames is not None:
            spin["frames"] = frames
        spin.update({k: v for k, v in options.items() if v is not None})
        req["turntable"] = spin
    else:
        unknown = set(options) - set(_CONVERT_KEYS)
        if unknown:
            raise TypeError(f"unknown conversion options {sorted(unknown)} (known: {', '.join(_CONVERT_KEYS)})")
        if frames is not None:
            raise ValueError("frames= is for turntable=")
        if manifest is not None:
            req["manifest"] = os.fspath(manifest)
            if output is not None:
                raise ValueError("output= is the template for glob=; a manifest names each job's output")
        else:
            req["glob"] = glob
            if output is None:
                raise ValueError("glob= needs output= (a template such as 'out/{stem}.binvox')")
            req["output"] = os.fspath(output)
        req.update({k: v for k, v in options.items() if v is not None})
    if shard is not None:
        req["shard"] = shard
    return req


def plan(manifest=None, **kwargs):
    """The jobs run() would run (dicts: kind, index, input, output, options, key), in order, sharded."""
    return _plan(request(manifest, **kwargs))[0]


def _plan(req):
    """(jobs as dicts, the same jobs as the planner's JSON texts, which the runners hand back as they are)."""
    texts = _vdbvox._batch_plan(json.dumps(req))
    return [json.loads(t) for t in texts], texts


def _claim_fault_kill():
    """FAULT_KILL_WORKER: whether this process is the one to die (the first to create the marker)."""
    spec = os.environ.get(FAULT_KILL_WORKER)
    if not spec:
        return None
    marker, _, delay = spec.partition(":")
    try:
        fd = os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return None
    os.write(fd, str(os.getpid()).encode())
    os.close(fd)
    return float(delay or 0)


def _kill_self():
    os.kill(os.getpid(), signal.SIGKILL)


def _run_chunk(job_texts, threads):
    """A Ray task's body: the jobs of one chunk, in order, as line dicts (with the worker that ran them)."""
    delay = _claim_fault_kill()
    if delay is not None:
        # Die `delay` seconds into the work, or as it ends, whichever comes first: never return.
        threading.Timer(delay, _kill_self).start()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    lines = []
    for text in job_texts:
        line = json.loads(_vdbvox._batch_run(text, threads))
        line["worker"] = worker
        lines.append(line)
    if delay is not None:
        _kill_self()
    return lines


class _Tally:
    """Lines settled in any order, handed on (printed, collected) in job order."""

    def __init__(self, count, on_line, progress):
        self.lines = [None] * count
        self.emitted = 0
        self.on_line = on_line
        self.progress = progress
        self.done = 0

    def settle(self, slot, line):
        self.lines[slot] = line
        self.done += 1
        if self.progress:
            self.progress(self.done, len(self.lines))
        while self.emitted < len(self.lines) and self.lines[self.emitted] is not None:
            if self.on_line:
                self.on_line(self.lines[self.emitted])
            self.emitted += 1

    def summary(self, **extra):
        settled = [line for line in self.lines if line is not None]
        count = {s: sum(1 for line in settled if line["status"] == s) for s in ("ok", "skipped", "failed")}
        retryable = sum(1 for line in settled if line["status"] == "failed" and line.get("retryable"))
        return {"summary": True, "jobs": len(self.lines), **count, "retryable": retryable,
                "not_run": len(self.lines) - len(settled), **extra}


def _failed_line(job, error, retryable):
    return {"index": job["index"], "status": "failed", "input": job["input"], "output": job["output"],
            "error": error, "retryable": retryable, "ms": 0.0}


def _run_local(jobs, texts, tally, workers, threads, fail_fast):
    threads_per_job = max(1, (threads or os.cpu_count() or 1) // workers)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending = {}
        queue = iter(range(len(jobs)))
        stop = False

        def submit():
            for i in queue:
                pending[pool.submit(_vdbvox._batch_run, texts[i], threads_per_job)] = i
                return True
            return False

        for _ in range(workers):
            submit()
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    i = pending.pop(future)
                    line = json.loads(future.result())
                    tally.settle(i, line)
                    stop = stop or (fail_fast and line["status"] == "failed")
                    if not stop:
                        submit()
        except BaseException:
            for future in pending:
                future.cancel()
            raise
    return {"runner": "local", "workers": workers, "threads_per_job": threads_per_job}


def _connect_ray(ray, address, init_args):
    """(started_here) — joins `address`, or starts a local cluster when there is none."""
    if ray.is_initialized():
        return False
    args = {"include_dashboard": False, "log_to_driver": False, **(init_args or {})}
    if address not in (None, True, "", "local"):
        args["address"] = address
    ray.init(**args)
    return True


def _run_ray(jobs, texts, tally, address, num_cpus, num_gpus, memory, retries, chunk, fail_fast, init_args):
    try:
        import ray
    except ImportError as e:
        raise ImportError("ray=...: Ray is not installed here ('pip install ray'; docs/SCALING.md)") from e
    started = _connect_ray(ray, address, init_args)
    try:
        threads = max(1, int(num_cpus))
        options = {"num_cpus": num_cpus, "num_gpus": num_gpus, "max_retries": retries, "retry_exceptions": False}
        if memory:
            options["memory"] = int(memory)
        # The workers' environment: the fault injection, when it is set here.
        if os.environ.get(FAULT_KILL_WORKER):
            options["runtime_env"] = {"env_vars": {FAULT_KILL_WORKER: os.environ[FAULT_KILL_WORKER]}}
        task = ray.remote(_run_chunk).options(**options)
        attempts = [0] * len(jobs)
        refs = {}

        def submit(slots):
            refs[task.remote([texts[i] for i in slots], threads)] = slots

        chunk = max(1, int(chunk))
        for start in range(0, len(jobs), chunk):
            submit(list(range(start, min(len(jobs), start + chunk))))
        stop = False
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                slots = refs.pop(ref)
                try:
                    lines = ray.get(ref)
                except (ray.exceptions.RayError, OSError) as e:
                    # Ray ran out of retries for a dying worker (or lost the node): each job failed, retryably.
                    reason = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
                    lines = [_failed_line(jobs[i], f"{jobs[i]['input']}: the Ray task failed: {reason}", True)
                             for i in slots]
                for i, line in zip(slots, lines):
                    if line["status"] == "failed" and line.get("retryable") and attempts[i] < retries and not stop:
                        attempts[i] += 1
                        submit([i])
                        continue
                    tally.settle(i, line)
                    stop = stop or (fail_fast and line["status"] == "failed")
            if stop:
                for ref in refs:
                    ray.cancel(ref, force=True)
                refs.clear()
        resources = ray.cluster_resources()
        return {"runner": "ray", "workers": int(resources.get("CPU", 0) // max(num_cpus, 1e-9)),
                "threads_per_job": threads, "retried": sum(attempts), "nodes": len(ray.nodes())}
    finally:
        if started:
            ray.shutdown()


def run(manifest=None, *, glob=None, output=None, turntable=None, frames=None, shard=None, ray=None, jobs=1,
        threads=None, num_cpus=1, num_gpus=0, memory=None, retries=2, chunk=1, fail_fast=False, on_line=None,
        progress=None, ray_init=None, **options):
    """Runs a batch and returns a BatchResult (lines in job order, summary).

    What to run, one of: `manifest` (a JSON Lines file, as for `vdbvox batch
    --manifest`); `glob` with `output` (a template with {stem} {name} {dir}
    {index}); `turntable` (a voxel or mesh file) with `output` (the frames
    folder) and `frames`.  options: the conversion defaults res, voxel_size,
    padding, solid, thin, store_normals, backend, max_memory; for a turntable also prefix,
    format, fps, gif, device ("cuda": give num_gpus=1 on Ray) and view (a dict
    of the render flags: size "640x360", mode, shadows, fov, lights, orbit,
    background "r,g,b,a", ...).  shard="i/N": that slice only.

    Where: ray=None runs here, `jobs` at once on a thread pool with
    threads // jobs threads each; ray=True joins the cluster ray.init() finds
    (RAY_ADDRESS) or starts a local one (ray_init: its arguments, e.g.
    {"num_cpus": 2}); ray="HOST:PORT" joins that cluster.  Per Ray task:
    num_cpus (also its threads), num_gpus, memory (bytes), chunk jobs;
    retries for dead workers and retryable failures.

    on_line(line) is called with each job's line in job order as soon as it
    and those before it are settled; progress(done, total) after each job.
    fail_fast stops starting jobs after the first failure.  A job's failure
    is in its line (status "failed", error, retryable), never raised; a bad
    request raises ValueError/OSError; Ctrl-C raises KeyboardInterrupt.
    """
    req = request(manifest, glob=glob, output=output, turntable=turntable, frames=frames, shard=shard, **options)
    planned, texts = _plan(req)
    tally = _Tally(len(planned), on_line, progress)
    start = time.perf_counter()
    if ray is None or ray is False:
        extra = _run_local(planned, texts, tally, max(1, min(int(jobs), len(planned) or 1)), threads, fail_fast)
    else:
        extra = _run_ray(planned, texts, tally, ray, num_cpus, num_gpus, memory, retries, chunk, fail_fast,
                         ray_init)
    summary = tally.summary(**extra)
    summary["ms"] = (time.perf_counter() - start) * 1000.0
    spin = req.get("turntable")
    if (spin and spin.get("gif", True) and shard is None and planned and summary["failed"] == 0
            and summary["not_run"] == 0):
        summary["gif"] = _vdbvox._batch_gif(json.dumps(req))
    return BatchResult(lines=tally.lines, summary=summary)


# ---- python -m vdbvox.batch -------------------------------------------------


def _progress_bar(stream):
    """A one-line bar on a terminal (jobs done / total, rate, ETA); None elsewhere."""
    if not stream.isatty():
        return None
    start = time.perf_counter()

    def show(done, total):
        elapsed = time.perf_counter() - start
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else 0.0
        width = 30
        filled = int(width * done / max(total, 1))
        stream.write(f"\rbatch [{'#' * filled}{'.' * (width - filled)}] {done}/{total} {rate:.1f} jobs/s "
                     f"ETA {eta:.0f}s ")
        if done == total:
            stream.write("\n")
        stream.flush()

    return show


def _parser():
    p = argparse.ArgumentParser(
        prog="python -m vdbvox.batch",
        description="Runs the jobs of `vdbvox batch` through the Python package: in this process, or as Ray tasks "
                    "(--ray). Same records, skips, shards and JSON lines as the CLI.")
    p.add_argument("manifest", nargs="?", help="JSON Lines manifest (as vdbvox batch --manifest)")
    p.add_argument("--manifest", dest="manifest_flag", metavar="FILE", help="the manifest, as a flag")
    p.add_argument("--glob", help="input files, e.g. 'meshes/**/*.obj' (quote it)")
    p.add_argument("-o", "--output", help="--glob: the output template ({stem} {name} {dir} {index}); "
                                          "--turntable: the frames folder")
    p.add_argument("--turntable", metavar="FILE", help="render FILE from --frames cameras orbiting it once")
    p.add_argument("--frames", type=int, help="turntable: frames in the turn (default 36)")
    p.add_argument("--prefix", help="turntable: frame file prefix (default frame)")
    p.add_argument("--format", help="turntable: frame image extension (default png)")
    p.add_argument("--fps", type=int, help="turntable: GIF frame rate (default 24)")
    p.add_argument("--no-gif", action="store_true", help="turntable: frames only")
    p.add_argument("--device", help="turntable: cpu or cuda (give --num-gpus 1 on Ray)")
    p.add_argument("--size", help="turntable: WIDTHxHEIGHT (default 640x360)")
    p.add_argument("--mode", help="turntable: first, average, mip, accumulate")
    p.add_argument("--shadows", action="store_true", help="turntable: shadow rays")
    p.add_argument("--light", action="append", help="turntable: x,y,z[,r,g,b[,intensity[,radius]]] (repeatable)")
    p.add_argument("--background", help="turntable: r,g,b[,a] in 0..1")
    p.add_argument("--res", type=int, help="mesh inputs: voxels along the longest axis (default 256)")
    p.add_argument("--voxel-size", type=float, help="mesh inputs: voxel edge in mesh units")
    p.add_argument("--padding", type=int, help="mesh inputs: empty voxels on every side (default 1)")
    p.add_argument("--solid", nargs="?", const="auto", choices=["auto", "exact", "winding"], help="fill the inside")
    p.add_argument("--thin", action="store_true", help="the thin 6-separating surface")
    p.add_argument("--store-normals", action="store_true", help="keep each surface voxel's normal")
    p.add_argument("--backend", help="the backend of every output")
    p.add_argument("--max-memory", help="memory budget per job, e.g. 8G")
    p.add_argument("--shard", help="run only slice i of N (i/N)")
    p.add_argument("--fail-fast", action="store_true", help="stop starting jobs after the first failure")
    local = p.add_argument_group("this machine (without --ray)")
    local.add_argument("--jobs", type=int, default=1, help="jobs at once (default 1)")
    local.add_argument("--threads", type=int, help="threads for the whole batch (default: all cores)")
    cluster = p.add_argument_group("Ray (--ray)")
    cluster.add_argument("--ray", nargs="?", const="", metavar="ADDRESS",
                         help="run as Ray tasks: without ADDRESS a local cluster (or RAY_ADDRESS's), with it that one")
    cluster.add_argument("--num-cpus", type=float, default=1, help="CPUs per task, also its threads (default 1)")
    cluster.add_argument("--num-gpus", type=float, default=0, help="GPUs per task (default 0)")
    cluster.add_argument("--memory", type=float, help="memory per task in bytes (Ray's scheduling resource)")
    cluster.add_argument("--retries", type=int, default=2, help="retries per job (dead worker, retryable failure)")
    cluster.add_argument("--chunk", type=int, default=1, help="jobs per Ray task (default 1)")
    return p


def main(argv=None):
    args = _parser().parse_args(argv)
    if args.manifest and args.manifest_flag:
        print("vdbvox: error: give the manifest once (positional or --manifest)", file=sys.stderr)
        return 2
    manifest = args.manifest or args.manifest_flag
    options = {"res": args.res, "voxel_size": args.voxel_size, "padding": args.padding, "solid": args.solid,
               "thin": args.thin or None, "store_normals": args.store_normals or None, "backend": args.backend,
               "max_memory": args.max_memory}
    if args.turntable:
        view = {k: v for k, v in {"size": args.size, "mode": args.mode, "shadows": args.shadows or None,
                                  "lights": args.light, "background": args.background}.items() if v is not None}
        options.update({"prefix": args.prefix, "format": args.format, "fps": args.fps,
                        "gif": False if args.no_gif else None, "device": args.device, "view": view or None})
    else:
        given = [f for f, v in (("--frames", args.frames), ("--size", args.size), ("--mode", args.mode),
                                ("--device", args.device)) if v is not None]
        if given:
            print(f"vdbvox: error: {', '.join(given)}: only for --turntable", file=sys.stderr)
            return 2

    def emit(line):
        print(json.dumps(line), flush=True)

    try:
        result = run(manifest, glob=args.glob, output=args.output, turntable=args.turntable, frames=args.frames,
                     shard=args.shard, ray=None if args.ray is None else (args.ray or True), jobs=args.jobs,
                     threads=args.threads, num_cpus=args.num_cpus, num_gpus=args.num_gpus, memory=args.memory,
                     retries=args.retries, chunk=args.chunk, fail_fast=args.fail_fast, on_line=emit,
                     progress=_progress_bar(sys.stderr), **options)
    except KeyboardInterrupt:
        print("vdbvox: interrupted: run the same command again to finish", file=sys.stderr)
        return EXIT_INTERRUPTED
    except (ValueError, TypeError, OSError, ImportError) as e:
        print(f"vdbvox: error: {e}", file=sys.stderr)
        return 1
    emit(result.summary)
    code = result.exit_code
    if code:
        failed = result.summary["failed"]
        print(f"vdbvox: error: {failed} of {result.summary['jobs']} jobs failed"
              f"{', each for a reason a rerun may not meet' if code == EXIT_SOME_RETRYABLE else ''}"
              " (their lines on stdout say why)", file=sys.stderr)
    return code


if __name__ == "__main__":
    # Through the module's own name, so Ray pickles the task as vdbvox.batch._run_chunk (a reference the
    # workers import), not as a function of this __main__.
    from vdbvox import batch as _batch

    sys.exit(_batch.main())
