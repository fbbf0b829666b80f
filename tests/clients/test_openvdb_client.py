#!/usr/bin/env python3
"""test_openvdb_client.py — vdbvox's .vdb files as OpenVDB's own Python module
(Debian's python3-openvdb) reads them: every grid a supported type, the voxel
counts vdbvox reports, and the values a DCC tool would show (density =
alpha / 255, Cd = linear RGB / 255).

    test_openvdb_client.py VDBVOX_EXE

Exits 77 (ctest: skipped) when pyopenvdb cannot be imported.
"""
import json
import math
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
            # Voxel (i,j,k) spans [i,i+1)^3 from vdbvox's origin: OpenVDB's
            # index point ijk is its centre, the map's scale and translation
            # exactly the doubles vdbvox reports, size and origin + size / 2
            # (a copied OpenVDB transform once rounded the scale).  The same
            # arithmetic as OpenVDB's map: ijk * scale + translation.
            size, origin = info["voxel_size"], info["origin"]
            for ijk in ((0, 0, 0), (7, 3, 5)):
                want = tuple(i * size + (o + 0.5 * size) for o, i in zip(origin, ijk))
                got = tuple(density.transform.indexToWorld(ijk))
                check(got == want, f"{name}: index {ijk} is at {got} in OpenVDB, {want} in vdbvox")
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
        # A mesh's stored normals and contours: a normal grid and a float
        # contour grid beside the two, in types pyopenvdb reads (an int32
        # grid would make it refuse the whole file).
        with open(os.path.join(tmp, "tet.obj"), "w") as f:
            f.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
        run(exe, "convert", "tet.obj", "n.vdb", "--res", "40", "--store-normals", cwd=tmp)
        path = os.path.join(tmp, "n.vdb")
        try:
            grids, _ = vdb.readAll(path)
        except Exception as e:
            check(False, f"n.vdb: readAll raised {type(e).__name__}: {e}")
            grids = []
        if grids:
            names = {g.name: type(g).__name__ for g in grids}
            check(names == {"density": "FloatGrid", "Cd": "Vec3SGrid", "normal": "Vec3SGrid",
                            "normal_contour": "FloatGrid"}, f"n.vdb: grids {names}")
            info = json.loads(run(exe, "info", "n.vdb", "--json", cwd=tmp))["volume"]
            normal = next(g for g in grids if g.name == "normal")
            check(normal.activeVoxelCount() == info["stored_normals"],
                  f"n.vdb: {normal.activeVoxelCount()} normals, vdbvox {info['stored_normals']}")
            contour = next(g for g in grids if g.name == "normal_contour")
            values = [v["value"] for v in contour.iterOnValues()]
            check(len(values) > 100 and all(0 <= v <= 65535 and v == int(v) for v in values),
                  f"n.vdb: {len(values)} contours, whole 16-bit numbers")
            check(all((int(v) & 0xFF) <= (int(v) >> 8) for v in values), "n.vdb: every contour has lo <= hi")
        # A grid another tool wrote rotated, mirrored or with voxels that are
        # not cubes is resampled onto axis-aligned cubes on import (OpenVDB's
        # resampleToMatch): quarter turns and mirrors voxel for voxel, so
        # every voxel keeps its world position exactly; a stretch trilinearly
        # onto the finest voxel size, over the same world box.
        def fog(label, matrix):
            grid = vdb.FloatGrid()
            grid.name = "density"
            grid.gridClass = vdb.GridClass.FOG_VOLUME
            grid.transform = vdb.createLinearTransform(matrix)
            grid.fill((0, 0, 0), (3, 3, 3), 1.0)
            vdb.write(os.path.join(tmp, label + ".vdb"), grids=[grid])
            return grid

        def world_centres(grid):
            out = set()
            for it in grid.citerOnValues():
                for x in range(it.min[0], it.max[0] + 1):
                    for y in range(it.min[1], it.max[1] + 1):
                        for z in range(it.min[2], it.max[2] + 1):
                            out.add(tuple(round(c, 6) for c in grid.transform.indexToWorld((x, y, z))))
            return out

        for label, matrix, how in (
                ("rotated", [[0, 1, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "voxel for voxel"),
                ("mirrored", [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], "voxel for voxel"),
                ("stretched", [[0.5, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [2, 0, 0, 1]], "trilinear")):
            source = fog(label, matrix)
            out = run(exe, "convert", label + ".vdb", label + "_ours.vdb", cwd=tmp)
            check(label in out and "resampled onto axis-aligned cubes" in out and how in out,
                  f"{label}: the import says it resampled ({how})")
            ours = next(g for g in vdb.readAll(os.path.join(tmp, label + "_ours.vdb"))[0] if g.name == "density")
            got, want = world_centres(ours), world_centres(source)
            if how == "voxel for voxel":
                check(got == want, f"{label}: the {len(want)} voxels keep their world positions exactly "
                                   f"({len(got)} read, {len(got & want)} in place)")
            else:
                size = ours.transform.voxelSize()[0]
                lo = [min(p[a] for p in want) for a in range(3)]
                hi = [max(p[a] for p in want) for a in range(3)]
                inside = all(lo[a] - 1.0 - 1e-6 <= p[a] <= hi[a] + 1.0 + 1e-6 for p in got for a in range(3))
                check(size == 0.5 and inside and len(got) >= 4 * 8 * 8,
                      f"{label}: {len(got)} voxels of {size} over the source's world box")
        # A stretch that finer cubes would multiply past the memory budget is
        # refused before OpenVDB allocates anything.
        thin = vdb.FloatGrid()
        thin.name = "density"
        thin.transform = vdb.createLinearTransform([[0.01, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        thin.fill((0, 0, 0), (199, 199, 199), 1.0)
        vdb.write(os.path.join(tmp, "thin.vdb"), grids=[thin])
        r = subprocess.run([exe, "info", "thin.vdb", "--max-memory", "4G"], cwd=tmp, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, timeout=60)
        check(r.returncode == 1 and "resampling onto cubes of 0.01" in r.stdout and "memory limit" in r.stdout,
              f"thin grid refused before resampling: exit {r.returncode}: {r.stdout.strip()}")
        # A level set at 30 degrees is rebuilt as a level set on the new
        # voxels: its surface voxels stay on the sphere.
        sphere = vdb.createLevelSetSphere(radius=12.0, center=(0, 0, 0), voxelSize=1.0, halfWidth=3.0)
        c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
        sphere.transform = vdb.createLinearTransform([[c, s, 0, 0], [-s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        vdb.write(os.path.join(tmp, "turned.vdb"), grids=[sphere])
        out = run(exe, "convert", "turned.vdb", "turned_ours.vdb", cwd=tmp)
        check("the level set rebuilt" in out, "turned level set: rebuilt on import")
        ours = next(g for g in vdb.readAll(os.path.join(tmp, "turned_ours.vdb"))[0] if g.name == "density")
        radii = [math.dist(p, (0.0, 0.0, 0.0)) for p in world_centres(ours)]
        check(len(radii) > 1000 and 10.5 <= min(radii) and max(radii) <= 13.5,
              f"turned level set: {len(radii)} surface voxels at radius {min(radii):.2f}..{max(radii):.2f} (12)")
    if failures:
        print(f"{len(failures)} failed")
        sys.exit(1)
    print("every check passed")


if __name__ == "__main__":
    main()
