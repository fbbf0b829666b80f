"""Shared fixtures of the Python module's tests.

The tests import the module the build made (PYTHONPATH=build/python, set by
ctest; build/venv has it on its path too) and compare it with the `vdbvox`
executable of the same build (VDBVOX_EXE).  Meshes are made here, by our own
code, and written with repr() floats so a file and the arrays it came from
hold the same doubles.
"""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import vdbvox

REPO = pathlib.Path(os.environ.get("VDBVOX_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHARED = pathlib.Path(os.environ.get("VDBVOX_SHARED_DATA_DIR", REPO.parent / "shared" / "data"))


def cli_path():
    exe = os.environ.get("VDBVOX_EXE") or str(REPO / "build" / "bin" / "vdbvox")
    if not os.path.exists(exe):
        pytest.skip(f"the vdbvox executable is not built ({exe})")
    return exe


def run_cli(*args, check=True):
    """Runs the vdbvox executable; returns the CompletedProcess (text)."""
    proc = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError(f"vdbvox {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stderr}")
    return proc


def torus_mesh(major=32, minor=16, r_major=1.0, r_minor=0.35):
    """A closed, consistently oriented torus: (vertices float64 (N,3), faces int64 (M,3))."""
    u = np.linspace(0.0, 2.0 * np.pi, major, endpoint=False)
    v = np.linspace(0.0, 2.0 * np.pi, minor, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    x = (r_major + r_minor * np.cos(vv)) * np.cos(uu)
    y = r_minor * np.sin(vv)
    z = (r_major + r_minor * np.cos(vv)) * np.sin(uu)
    vertices = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(major):
        for j in range(minor):
            a = i * minor + j
            b = ((i + 1) % major) * minor + j
            c = ((i + 1) % major) * minor + (j + 1) % minor
            d = i * minor + (j + 1) % minor
            faces.append((a, c, b))
            faces.append((a, d, c))
    return vertices, np.asarray(faces, dtype=np.int64)


def write_obj(path, vertices, faces):
    with open(path, "w") as f:
        for p in vertices:
            f.write("v %r %r %r\n" % (float(p[0]), float(p[1]), float(p[2])))
        for t in faces:
            f.write("f %d %d %d\n" % (t[0] + 1, t[1] + 1, t[2] + 1))


@pytest.fixture(scope="session")
def torus():
    return torus_mesh()


@pytest.fixture(scope="session")
def torus_obj(tmp_path_factory, torus):
    path = tmp_path_factory.mktemp("mesh") / "torus.obj"
    write_obj(path, *torus)
    return path


@pytest.fixture()
def cli():
    return run_cli


def shared_file(*parts):
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"shared test data absent: {path}")
    return path


def voxel_set(volume):
    """{(x, y, z): (r, g, b, a)} of a Volume."""
    return dict(zip(map(tuple, volume.coords().tolist()), map(tuple, volume.colors().tolist())))


def shared_meshes(count):
    """`count` mesh files spread evenly over the shared data's sorted list (Thingi10K's problem meshes
    among them), as the CLI's batch test picks them; skips when fewer exist."""
    root = SHARED / "meshes"
    found = sorted(str(p) for p in root.rglob("*") if p.suffix in (".obj", ".ply", ".off", ".stl")
                   and p.is_file() and p.stat().st_size < 8_000_000) if root.is_dir() else []
    if len(found) < count:
        pytest.skip(f"needs {count} meshes in {root} (found {len(found)})")
    return [found[i * len(found) // count] for i in range(count)]


def write_manifest(path, jobs):
    """A JSON Lines manifest of dicts."""
    import json

    with open(path, "w") as f:
        for job in jobs:
            f.write(json.dumps(job) + "\n")
    return path


def batch_lines(text):
    """The JSON lines of a batch's stdout, as dicts."""
    import json

    return [json.loads(line) for line in text.splitlines() if line.startswith("{")]


def comparable(line):
    """A job's line without what differs between runs and runners (time, output folder, worker)."""
    return {k: v for k, v in line.items() if k not in ("ms", "output", "worker", "render_ms")}
