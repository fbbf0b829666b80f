#!/usr/bin/env python3
"""test_damaged_vdb.py — a damaged .vdb never takes vdbvox down.

OpenVDB 10 as Debian ships it keeps its assertions and crashes on some
damaged Blosc blocks; vdbvox reads .vdb files in a child process
(vdb_backend/src/vdb_contained_read.h).  This writes a Blosc-compressed fog
volume with OpenVDB's own Python module, damages 150 copies of it (1 to 8
random bytes each, a fixed seed: on vdbvox before the containment five of
these made `vdbvox info` die of SIGSEGV or SIGABRT) and requires every
`vdbvox info` to exit 0 or 1, with a sentence naming the file for 1.

    test_damaged_vdb.py VDBVOX_EXE

Exits 77 (ctest: skipped) when pyopenvdb cannot be imported.
"""
import os
import random
import subprocess
import sys
import tempfile

try:
    import pyopenvdb as vdb
except ImportError as e:  # not installed on this machine
    print(f"skipped: pyopenvdb is not importable ({e}); apt-get install python3-openvdb")
    sys.exit(77)

TRIES = 150


def write_fog(path):
    """A ball of varying density, written as pyopenvdb writes (Blosc where built in)."""
    g = vdb.FloatGrid()
    g.name = "density"
    g.gridClass = vdb.GridClass.FOG_VOLUME
    acc = g.getAccessor()
    for x in range(-20, 20):
        for y in range(-20, 20):
            for z in range(-20, 20):
                if x * x + y * y + z * z < 400:
                    acc.setValueOn((x, y, z), 0.5 + 0.01 * ((x * 7 + y * 3 + z) % 50))
    vdb.write(path, grids=[g])
    # The header's UUID (36 characters after the magic, versions and flags)
    # is random: a fixed one makes the damaged copies the same on every run.
    data = bytearray(open(path, "rb").read())
    at = data.index(b"-") - 8
    data[at:at + 36] = b"00000000-0000-4000-8000-000000000000"
    open(path, "wb").write(data)


def main():
    exe = sys.argv[1]
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        clean = os.path.join(tmp, "fog.vdb")
        write_fog(clean)
        base = open(clean, "rb").read()
        rng = random.Random(7)
        refused = 0
        for i in range(TRIES):
            damaged = bytearray(base)
            for _ in range(rng.randint(1, 8)):
                damaged[rng.randrange(len(damaged))] = rng.randrange(256)
            path = os.path.join(tmp, f"damaged-{i}.vdb")
            with open(path, "wb") as f:
                f.write(damaged)
            r = subprocess.run([exe, "info", path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
            r.stdout = r.stdout[:2000].decode(errors="replace")
            if r.returncode == 1:
                refused += 1
                if f"vdbvox: error: {path}:" not in r.stdout:
                    failures.append(f"try {i}: the refusal does not name the file:\n{r.stdout}")
            elif r.returncode != 0:
                failures.append(f"try {i}: vdbvox info exited {r.returncode} (a crash):\n{r.stdout[-500:]}")
            if os.environ.get("KEEP_DAMAGED") and r.returncode == 1 and path not in r.stdout:
                os.rename(path, os.path.join(os.environ["KEEP_DAMAGED"], f"damaged-{i}.vdb"))
            else:
                os.remove(path)
        print(f"{TRIES} damaged files: {refused} refused with a sentence, {TRIES - refused - len(failures)} read")
        if refused == 0:
            failures.append("no damaged file was refused: the damage did not reach the reader")
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
