"""Long calls release the GIL, stop on Ctrl-C, and leak nothing."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import vdbvox
from conftest import torus_mesh


def _job():
    # A few tenths of a second of single-threaded voxelization (0.17 s on the
    # EPYC VM of 2026-12, where res=448 took 85 ms, too short to time).
    vertices, faces = torus_mesh(major=256, minor=96)
    return lambda: vdbvox.voxelize(vertices, faces, res=640, threads=1)


def test_two_threads_voxelize_in_parallel():
    if (os.cpu_count() or 1) < 2:
        pytest.skip("needs 2 cores")
    job = _job()
    job()  # warm up (page faults, first-use initialisation)

    def one_then_two():
        start = time.perf_counter()
        job()
        one = time.perf_counter() - start
        threads = [threading.Thread(target=job) for _ in range(2)]
        start = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return one, time.perf_counter() - start

    # The best of three tries: a ratio within one try, noise from elsewhere only raises it.
    one, two = min((one_then_two() for _ in range(3)), key=lambda p: p[1] / p[0])
    ratio = two / one
    print(f"one call {one * 1000:.0f} ms, two in parallel {two * 1000:.0f} ms: {ratio:.2f}x")
    assert one > 0.1, "the job is too short to measure"
    # With the GIL held the two calls would run one after the other (2x).
    assert ratio < 1.6


def test_other_python_threads_run_during_a_long_call():
    job = _job()
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.005)

    t = threading.Thread(target=ticker)
    t.start()
    start = time.perf_counter()
    job()
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(during) >= 0.5 * (end - start) / 0.005 * 0.5, f"{len(during)} ticks in {end - start:.2f} s"


def test_ctrl_c_stops_a_long_call_with_keyboard_interrupt():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only")
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt, match=r"interrupted while"):
        vdbvox.generate("noise", res=768, backend="octree", threads=1)  # many seconds if not stopped
    elapsed = time.perf_counter() - start
    timer.cancel()
    assert elapsed < 5.0, f"took {elapsed:.1f} s to stop"
    # Python's own handler is back: a second SIGINT is a normal KeyboardInterrupt.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    # And the next call runs to the end.
    assert len(vdbvox.generate("sphere", res=16)) > 0


def _rss_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def test_no_leak_over_a_thousand_load_voxelize_render_cycles(tmp_path):
    vertices, faces = torus_mesh(major=24, minor=12)
    path = tmp_path / "t.mxo"
    vdbvox.voxelize(vertices, faces, res=24).save(path)

    def cycle():
        vol = vdbvox.load(path)
        vox = vdbvox.voxelize(vertices, faces, res=24)
        image, stats = vdbvox.render(vox, 24, 16, threads=1)
        coords = vol.coords()
        assert len(coords) == len(vol) and image.shape == (16, 24, 4)
        try:
            vdbvox.load(tmp_path / "missing.mxo")
        except FileNotFoundError:
            pass

    for _ in range(100):
        cycle()
    before = _rss_mib()
    for _ in range(1000):
        cycle()
    growth = _rss_mib() - before
    print(f"RSS grew {growth:.2f} MiB over 1000 cycles")
    assert growth < 8.0
