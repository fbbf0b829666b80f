"""Interop with the Python mesh ecosystem: trimesh objects go straight in, and
what trimesh reads from our exported files is what we voxelized."""
import numpy as np
import pytest

import vdbvox
from conftest import voxel_set

trimesh = pytest.importorskip("trimesh", reason="trimesh is not installed (pip install trimesh)")


def test_a_trimesh_object_voxelizes_like_its_arrays(torus):
    vertices, faces = torus
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    assert mesh.is_watertight
    from_object = vdbvox.voxelize(mesh, res=64, solid=True)
    from_arrays = vdbvox.voxelize(vertices, faces, res=64, solid=True)
    assert len(from_object) > 0
    assert voxel_set(from_object) == voxel_set(from_arrays)
    assert from_object.stages["solid_method"] == "exact"


def test_solid_volume_matches_trimesh_volume(torus):
    vertices, faces = torus
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    vol = vdbvox.voxelize(mesh, res=192, solid=True)
    voxel_volume = len(vol) * vol.voxel_size**3
    # Voxel centres inside the surface: within 2% of the exact enclosed volume at 192^3.
    assert abs(voxel_volume - mesh.volume) / mesh.volume < 0.02


def test_trimesh_reads_our_cube_mesh_export(tmp_path, cli, torus_obj):
    vol_path = tmp_path / "t.mxo"
    vdbvox.voxelize_file(torus_obj, res=24).save(vol_path)
    cli("convert", vol_path, tmp_path / "cubes.ply")
    cubes = trimesh.load(tmp_path / "cubes.ply", process=False)
    lo, hi = vdbvox.load(vol_path).world_bounds
    assert np.allclose(cubes.bounds, [lo, hi])
    assert len(cubes.faces) > 0


def test_render_takes_a_trimesh_object(torus):
    mesh = trimesh.Trimesh(*torus, process=False)
    image, stats = vdbvox.render(mesh, 40, 30)
    assert image[..., 3].max() == 1.0 and stats["rays"] >= 1200
