#!/usr/bin/env python3
"""test_openvdb_client.py — vdbvox's .vdb files as OpenVDB's own Python module
(Debian's python3-openvdb) reads them: every grid a supported type, the voxel
counts vdbvox reports, and the values a DCC tool would show (density =
alpha / 255, Cd = linear RGB / 255).

    test_openvdb_client.py VDBVOX_EXE

Exits 77 (ctest: skipped) when pyopenvdb cannot be imported.
"""
import json
import os
import subprocess
import sys
import tempfile

try:
    import pyopenvdb as vdb
except ImportError as e:  # not installed on this machine
    print(f"skipped: pyopenvdb is not importable ({e}); apt-get install python3-openvdb")
    sys.exit(77)


def run(*args, cwd):
    r = subprocess.run(list(args), cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(args)} exited {r.returncode}:\n{r.stdout}")
    return r.stdout


def main():
    exe = sys.argv[1]
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    with tempfile.TemporaryDirectory() as tmp:
        run(exe, "generate", "sphere", "--res", "32", "--color", "90,160,250,128", "-o", "s.vdb", cwd=tmp)
        run(exe, "generate", "torus", "--res", "48", "-o", "t.mxo", cwd=tmp)
        run(exe, "convert", "t.mxo", "t.vdb", cwd=tmp)
        for name in ("s.vdb", "t.vdb"):
            path = os.path.join(tmp, name)
            try:
                metadata = vdb.readAllGridMetadata(path)
            except Exception as e:  # the failure issue 18 reported: int32 grids
                check(False, f"{name}: readAllGridMetadata raised {type(e).__name__}: {e}")
                continue
            names = {m.name: type(m).__name__ for m in metadata}
            check(names == {"density": "FloatGrid", "Cd": "Vec3SGrid"}, f"{name}: grids {names}")
            grids, _ = vdb.readAll(path)
            info = json.loads(run(exe, "info", name, "--json", cwd=tmp))["volume"]
            for g in grids:
                check(g.activeVoxelCount() == info["active_voxels"],
                      f"{name}: {g.name} has {g.activeVoxelCount()} active voxels, vdbvox {info['active_voxels']}")
            density = next(g for g in grids if g.name == "density")
            check(density.gridClass == vdb.GridClass.FOG_VOLUME, f"{name}: density is a fog volume")
        # The sphere is one colour: every voxel says so.
        grids, _ = vdb.readAll(os.path.join(tmp, "s.vdb"))
        density = next(g for g in grids if g.name == "density")
        cd = next(g for g in grids if g.name == "Cd")
        lo, hi = density.evalMinMax()
        check(abs(lo - 128 / 255) < 1e-6 and abs(hi - 128 / 255) < 1e-6, f"density = 128/255 everywhere ({lo}, {hi})")
        acc = cd.getConstAccessor()
        ijk = next(iter(density.iterOnValues()))["min"]
        value = acc.getValue(ijk)
        want = (90 / 255, 160 / 255, 250 / 255)
        check(all(abs(a - b) < 1e-6 for a, b in zip(value, want)), f"Cd at {ijk} = {value}, want {want}")
    if failures:
        print(f"{len(failures)} failed")
        sys.exit(1)
    print("every check passed")


if __name__ == "__main__":
    main()
