"""The module and the `vdbvox` executable agree: the same input and options
give the same voxels, the same file bytes and the same pixels."""
import numpy as np
import pytest

import vdbvox
from conftest import shared_file, voxel_set

OUTPUTS = ["mxo", "vdb", "vxd", "binvox", "vox", "nvdb"]


def same_bytes(a, b):
    """Byte equality; a .vdb header carries a random UUID per write (OpenVDB's
    io::Archive, bytes 21..56), so two writes of one grid differ there alone."""
    x, y = a.read_bytes(), b.read_bytes()
    if a.suffix == ".vdb":
        assert len(x) == len(y) and x[:21] == y[:21]
        x, y = x[57:], y[57:]
    return x == y


@pytest.mark.parametrize("solid", [False, True])
def test_voxelize_arrays_equals_cli_convert(tmp_path, cli, torus, torus_obj, solid):
    vertices, faces = torus
    out = tmp_path / "cli.mxo"
    cli("convert", torus_obj, out, "--res", 96, *(["--solid"] if solid else []))
    from_cli = vdbvox.load(out)
    from_arrays = vdbvox.voxelize(vertices, faces, res=96, solid=solid)
    from_file = vdbvox.voxelize_file(torus_obj, res=96, solid=solid)
    assert len(from_arrays) > 1000
    assert voxel_set(from_arrays) == voxel_set(from_cli)
    assert voxel_set(from_file) == voxel_set(from_cli)
    assert from_arrays.extent == from_cli.extent
    assert from_arrays.voxel_size == from_cli.voxel_size and from_arrays.origin == from_cli.origin
    if solid:
        assert from_arrays.stages["solid_method"] == "exact"


def test_float32_vertices_and_int32_faces_voxelize_as_float64(torus):
    vertices, faces = torus
    v32 = vertices.astype(np.float32)
    a = vdbvox.voxelize(v32, faces.astype(np.int32), res=64)
    b = vdbvox.voxelize(v32.astype(np.float64), faces, res=64)
    assert voxel_set(a) == voxel_set(b)


@pytest.mark.parametrize("ext", OUTPUTS)
def test_saved_files_are_byte_identical_to_cli_convert(tmp_path, cli, torus_obj, ext):
    res = 64
    cli_out = tmp_path / f"cli.{ext}"
    py_out = tmp_path / f"py.{ext}"
    cli("convert", torus_obj, cli_out, "--res", res)
    vdbvox.voxelize_file(torus_obj, res=res).save(py_out)
    assert same_bytes(py_out, cli_out)


@pytest.mark.parametrize("ext", ["mxo", "vdb", "vxd"])
def test_generated_files_are_byte_identical_to_cli_generate(tmp_path, cli, ext):
    cli_out = tmp_path / f"cli.{ext}"
    py_out = tmp_path / f"py.{ext}"
    cli("generate", "sphere", "--res", 48, "--param", "radius=0.6,center=0;0.1;0", "-o", cli_out)
    backend = {"mxo": "octree", "vdb": "vdb", "vxd": "dense"}[ext]
    vdbvox.generate("sphere", res=48, radius=0.6, center=(0, 0.1, 0), backend=backend).save(py_out)
    assert same_bytes(py_out, cli_out)


def test_generated_normals_are_byte_identical_to_cli_generate(tmp_path, cli):
    cli("generate", "torus", "--res", 48, "--store-normals", "-o", tmp_path / "cli.mxo")
    vol = vdbvox.generate("torus", res=48, store_normals=True)
    assert vol.stages["stored_normals"] > 500
    vol.save(tmp_path / "py.mxo")
    assert same_bytes(tmp_path / "py.mxo", tmp_path / "cli.mxo")


def test_scene_dict_equals_scene_file(tmp_path, cli):
    scene = {
        "resolution": 40,
        "shapes": [{"shape": "sphere", "radius": 0.9}, {"shape": "box", "half_size": [0.5, 0.5, 1.2], "op": "difference"}],
    }
    import json

    path = tmp_path / "scene.json"
    path.write_text(json.dumps(scene))
    cli("generate", "--scene", path, "-o", tmp_path / "cli.mxo")
    assert voxel_set(vdbvox.generate(scene=scene)) == voxel_set(vdbvox.load(tmp_path / "cli.mxo"))
    assert voxel_set(vdbvox.generate(scene=path)) == voxel_set(vdbvox.load(tmp_path / "cli.mxo"))


@pytest.mark.parametrize(
    "flags,kwargs",
    [
        ([], {}),
        (["--shadows", "--light", "2,3,2,1,0.9,0.8,1.5"], {"shadows": True, "lights": [(2, 3, 2, 1, 0.9, 0.8, 1.5)]}),
        (["--mode", "mip"], {"mode": "mip"}),
        (["--camera", "2.5,1.25,2", "--look-at", "0,0.1,0", "--fov", "35"], {"camera": (2.5, 1.25, 2), "look_at": (0, 0.1, 0), "fov": 35}),
        (["--normals", "gradient", "--ambient", "0.3", "--background", "0.1,0.2,0.3,1"], {"normals": "gradient", "ambient": 0.3, "background": (0.1, 0.2, 0.3, 1)}),
        (["--spp", "4", "--shadows"], {"spp": 4, "shadows": True}),
        (["--lod", "4"], {"lod": 4}),
        (["--lod", "auto", "--camera", "12,6,10"], {"lod": "auto", "camera": (12, 6, 10)}),
        (["--simd", "off", "--shadows"], {"simd": "off", "shadows": True}),
        (["--simd", "sse4"], {"simd": "sse4"}),
    ],
)
def test_render_equals_cli_render_bit_for_bit(tmp_path, cli, torus_obj, flags, kwargs):
    vox = tmp_path / "t.mxo"
    cli("convert", torus_obj, vox, "--res", 64)
    cli("render", vox, "-o", tmp_path / "cli.exr", "--size", "96x64", *flags)
    want = vdbvox.read_image(tmp_path / "cli.exr")
    image, stats = vdbvox.render(vdbvox.load(vox), 96, 64, **kwargs)
    assert image.dtype == np.float32 and image.shape == (64, 96, 4)
    assert stats["rays"] >= 96 * 64
    assert np.array_equal(image, want)
    assert image[..., 3].max() == 1.0  # the torus is in the picture
    vdbvox.write_image(tmp_path / "py.png", image)
    cli("render", vox, "-o", tmp_path / "cli.png", "--size", "96x64", *flags)
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


def test_stored_normals_from_python_equal_the_cli(tmp_path, cli, torus, torus_obj):
    """voxelize(store_normals=True) keeps what convert --store-normals keeps;
    render() shades with them by default, as `vdbvox render` does."""
    vox = tmp_path / "t.mxo"
    cli("convert", torus_obj, vox, "--res", 64, "--store-normals")
    cli("render", vox, "-o", tmp_path / "cli.exr", "--size", "96x64")
    want = vdbvox.read_image(tmp_path / "cli.exr")
    vertices, faces = torus
    vol = vdbvox.voxelize(vertices, faces, res=64, store_normals=True)
    assert vol.statistics()["stored_normals"] == vdbvox.load(vox).statistics()["stored_normals"] > 1000
    stored, stats = vdbvox.render(vdbvox.load(vox), 96, 64)
    assert np.array_equal(stored, want)
    assert np.array_equal(vdbvox.render(vol, 96, 64)[0], want)
    face, _ = vdbvox.render(vdbvox.load(vox), 96, 64, normals="face")
    assert not np.array_equal(face, stored)  # the normals change the shading
    assert "stored_normals" not in vdbvox.voxelize(vertices, faces, res=32).statistics()


def test_level_set_normals_from_python_equal_the_cli(tmp_path, cli):
    """load(store_normals=True) keeps a .vdb level set's SDF gradient, as
    convert --store-normals does, and renders the same picture."""
    sphere = shared_file("vdb", "cortex_sphere.vdb")
    vox = tmp_path / "s.mxo"
    cli("convert", sphere, vox, "--store-normals")
    cli("render", vox, "-o", tmp_path / "cli.exr", "--size", "96x64")
    want = vdbvox.read_image(tmp_path / "cli.exr")
    vol = vdbvox.load(sphere, store_normals=True)
    assert vol.statistics()["stored_normals"] == vdbvox.load(vox).statistics()["stored_normals"] > 1000
    assert np.array_equal(vdbvox.render(vol, 96, 64)[0], want)
    assert "stored_normals" not in vdbvox.load(sphere).statistics()


def test_mesh_baseline_equals_cli(tmp_path, cli, torus, torus_obj):
    cli("render", torus_obj, "-o", tmp_path / "cli.exr", "--backend", "mesh", "--size", "80x60", "--shadows")
    want = vdbvox.read_image(tmp_path / "cli.exr")
    vertices, faces = torus
    image, _ = vdbvox.render(vertices, 80, 60, faces=faces, shadows=True)
    assert np.array_equal(image, want)
    from_path, _ = vdbvox.render(torus_obj, 80, 60, shadows=True)
    assert np.array_equal(from_path, want)


def test_bunny_solid_matches_cli(tmp_path, cli):
    bunny = shared_file("meshes", "stanford", "bunny", "bun_zipper.ply")
    out = tmp_path / "bunny.mxo"
    cli("convert", bunny, out, "--res", 128, "--solid")
    vol = vdbvox.voxelize_file(bunny, res=128, solid=True)
    assert vol.stages["solid_method"] == "winding"
    assert voxel_set(vol) == voxel_set(vdbvox.load(out))
    vertices, faces = vdbvox.read_mesh(bunny)
    assert voxel_set(vdbvox.voxelize(vertices, faces, res=128, solid=True)) == voxel_set(vol)


def test_simd_ways_render_the_same_pixels(tmp_path, cli, torus_obj):
    """First-hit rays walked one at a time or in SIMD lanes: one image, and
    the statistics say which way was taken."""
    vox = tmp_path / "t.mxo"
    cli("convert", torus_obj, vox, "--res", 64)
    volume = vdbvox.load(vox)
    single, s_stats = vdbvox.render(volume, 80, 48, simd="off", shadows=True)
    lanes, l_stats = vdbvox.render(volume, 80, 48, simd="sse4", shadows=True)
    assert s_stats["traversal"] == "single rays"
    assert l_stats["traversal"] == "packets of 4, sse4"
    assert single[..., 3].max() == 1.0
    assert np.array_equal(single, lanes)
    with pytest.raises(ValueError, match="unknown ray SIMD 'fast'"):
        vdbvox.render(volume, 8, 8, simd="fast")
