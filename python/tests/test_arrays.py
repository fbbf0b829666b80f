"""NumPy in and out: dense <-> Volume <-> coords round trips, the dtypes each
argument accepts or refuses, strides, shapes, edits, and the copies made."""
import numpy as np
import pytest

import vdbvox
from conftest import voxel_set

BACKENDS = ["octree", "dag", "vdb", "dense"]


def random_occupancy(shape, fill, seed):
    rng = np.random.default_rng(seed)
    return rng.random(shape) < fill


@pytest.mark.parametrize("backend", BACKENDS)
def test_dense_round_trip_keeps_every_voxel(backend):
    occ = random_occupancy((23, 17, 31), 0.2, 1)
    vol = vdbvox.from_dense(occ, backend=backend)
    assert vol.backend == backend
    assert vol.shape == (23, 17, 31)
    assert len(vol) == int(occ.sum())
    back = vol.to_dense()
    assert back.dtype == np.bool_ and back.shape == occ.shape
    assert np.array_equal(back, occ)


@pytest.mark.parametrize("backend", BACKENDS)
def test_rgba_round_trip_keeps_colours(backend):
    rng = np.random.default_rng(2)
    rgba = rng.integers(0, 256, size=(9, 10, 11, 4), dtype=np.uint8)
    rgba[..., 3][rng.random((9, 10, 11)) < 0.6] = 0  # empty voxels
    vol = vdbvox.from_dense(rgba, backend=backend)
    dense = vol.to_dense(np.uint8)
    occupied = rgba[..., 3] != 0
    assert np.array_equal(dense[..., 3] != 0, occupied)
    assert np.array_equal(dense[occupied], rgba[occupied])
    assert np.all(dense[~occupied] == 0)


def test_coords_and_colors_agree_with_to_dense():
    occ = random_occupancy((16, 16, 16), 0.3, 3)
    vol = vdbvox.from_dense(occ, color=(10, 20, 30, 255))
    coords, colors = vol.coords(), vol.colors()
    assert coords.dtype == np.int32 and coords.shape == (len(vol), 3)
    assert colors.dtype == np.uint8 and colors.shape == (len(vol), 4)
    assert np.all(colors == (10, 20, 30, 255))
    rebuilt = np.zeros(occ.shape, bool)
    rebuilt[tuple(coords.T)] = True
    assert np.array_equal(rebuilt, occ)


def test_from_coords_round_trip_with_colours_and_extent():
    rng = np.random.default_rng(4)
    coords = np.unique(rng.integers(-20, 20, size=(500, 3)), axis=0)
    colors = rng.integers(1, 256, size=(len(coords), 4), dtype=np.uint8)
    vol = vdbvox.from_coords(coords, colors, voxel_size=0.5, origin=(1, 2, 3))
    assert vol.extent == (tuple(coords.min(0)), tuple(coords.max(0)))
    assert vol.voxel_size == 0.5 and vol.origin == (1.0, 2.0, 3.0)
    got = voxel_set(vol)
    want = dict(zip(map(tuple, coords.tolist()), map(tuple, colors.tolist())))
    assert got == want
    big = vdbvox.from_coords(coords, extent=((-32, -32, -32), (31, 31, 31)))
    assert big.shape == (64, 64, 64) and len(big) == len(coords)


@pytest.mark.parametrize("dtype", [np.int8, np.int16, np.int32, np.int64, np.uint16, np.uint32, np.uint64])
def test_every_integer_dtype_is_accepted_for_coords(dtype):
    coords = np.array([[1, 2, 3], [4, 5, 6]], dtype=dtype)
    assert voxel_set(vdbvox.from_coords(coords)).keys() == {(1, 2, 3), (4, 5, 6)}


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.bool_, np.complex64])
def test_non_integer_coords_are_refused_naming_the_dtype(dtype):
    coords = np.array([[1, 2, 3]], dtype=dtype)
    with pytest.raises(ValueError, match=r"coords: expected an integer dtype.*got an array of dtype " + np.dtype(dtype).name):
        vdbvox.from_coords(coords)


@pytest.mark.parametrize("shape", [(5,), (5, 2), (5, 4), (2, 3, 3)])
def test_wrong_shapes_are_refused_with_the_shape(shape):
    with pytest.raises(ValueError, match=r"coords: expected shape \(N, 3\).*shape \(" + str(shape[0])):
        vdbvox.from_coords(np.zeros(shape, np.int32))


def test_non_contiguous_inputs_read_the_same_voxels():
    occ = random_occupancy((20, 30, 40), 0.25, 5)
    transposed = np.ascontiguousarray(occ.transpose(2, 1, 0)).transpose(2, 1, 0)  # Fortran-ordered view
    assert not transposed.flags.c_contiguous
    strided = np.zeros((40, 30, 40), bool)
    strided[::2] = occ
    view = strided[::2]
    assert not view.flags.c_contiguous
    reference = voxel_set(vdbvox.from_dense(occ))
    assert voxel_set(vdbvox.from_dense(transposed)) == reference
    assert voxel_set(vdbvox.from_dense(view)) == reference
    coords = np.argwhere(occ)
    columns = np.asfortranarray(coords)
    every_other = np.repeat(coords, 2, axis=0)[::2]
    assert voxel_set(vdbvox.from_coords(columns, extent=((0, 0, 0), (19, 29, 39)))) == reference
    assert voxel_set(vdbvox.from_coords(every_other, extent=((0, 0, 0), (19, 29, 39)))) == reference


@pytest.mark.parametrize("dtype", [np.uint8, np.int32, np.float32, np.float64])
def test_dense_occupancy_means_non_zero_in_any_numeric_dtype(dtype):
    occ = random_occupancy((8, 8, 8), 0.5, 6)
    values = occ.astype(dtype) * 3
    assert np.array_equal(vdbvox.from_dense(values).to_dense(), occ)


def test_dense_rgba_must_be_bytes_and_dims_must_fit():
    with pytest.raises(ValueError, match=r"RGBA bytes: expected uint8, got float32"):
        vdbvox.from_dense(np.zeros((4, 4, 4, 4), np.float32))
    with pytest.raises(ValueError, match=r"expected an \(X, Y, Z\) occupancy array.*got 2 dimensions"):
        vdbvox.from_dense(np.zeros((4, 4), bool))
    with pytest.raises(ValueError, match=r"every axis needs 1"):
        vdbvox.from_dense(np.zeros((0, 4, 4), bool))


def test_lists_work_where_arrays_do():
    vol = vdbvox.from_coords([[0, 0, 0], [1, 1, 1]], colors=[[255, 0, 0], [0, 255, 0]])
    assert voxel_set(vol) == {(0, 0, 0): (255, 0, 0, 255), (1, 1, 1): (0, 255, 0, 255)}


def test_float_colours_are_zero_to_one_and_checked():
    vol = vdbvox.from_coords([[0, 0, 0]], colors=np.array([[1.0, 0.5, 0.0, 1.0]], np.float32))
    assert vol.get((0, 0, 0)) == (255, 128, 0, 255)
    with pytest.raises(ValueError, match=r"colors\[0, 0\] is 2: float colours are 0..1"):
        vdbvox.from_coords([[0, 0, 0]], colors=np.array([[2.0, 0, 0]]))
    with pytest.raises(ValueError, match=r"colors: 1 rows for 2 items"):
        vdbvox.from_coords([[0, 0, 0], [1, 1, 1]], colors=np.array([[1, 2, 3]], np.uint8))


@pytest.mark.parametrize("backend", BACKENDS)
def test_edits_set_get_erase_insert(backend):
    vol = vdbvox.from_coords([[0, 0, 0]], extent=((0, 0, 0), (7, 7, 7)), backend=backend)
    vol.set((1, 2, 3), (9, 8, 7, 255))
    assert vol.get((1, 2, 3)) == (9, 8, 7, 255)
    assert vol.get((4, 4, 4)) is None
    vol.insert(np.array([[5, 5, 5], [6, 6, 6]]), colors=np.array([[1, 1, 1, 255], [2, 2, 2, 255]], np.uint8))
    assert len(vol) == 4
    assert vol.erase((5, 5, 5)) == 1
    assert vol.erase(np.array([[6, 6, 6], [7, 7, 7]])) == 1  # (7,7,7) was empty
    assert voxel_set(vol).keys() == {(0, 0, 0), (1, 2, 3)}
    vol.set((0, 0, 0), (0, 0, 0, 0))  # alpha 0 erases
    assert len(vol) == 1
    with pytest.raises(ValueError, match=r"set: \(8, 0, 0\) lies outside the volume's extent"):
        vol.set((8, 0, 0))


def test_convert_keeps_voxels_and_placement():
    occ = random_occupancy((12, 12, 12), 0.4, 7)
    vol = vdbvox.from_dense(occ, voxel_size=0.25, origin=(-1, 0, 1))
    for backend in BACKENDS:
        c = vol.convert(backend)
        assert c.backend == backend
        assert voxel_set(c) == voxel_set(vol)
        assert c.voxel_size == 0.25 and c.origin == (-1.0, 0.0, 1.0)


def test_properties_and_statistics():
    vol = vdbvox.from_coords([[2, 3, 4], [5, 6, 7]], extent=((0, 0, 0), (9, 9, 9)), voxel_size=2.0)
    assert vol.bounds == ((2, 3, 4), (5, 6, 7))
    assert vol.world_bounds == ((4.0, 6.0, 8.0), (12.0, 14.0, 16.0))
    stats = vol.statistics()
    assert isinstance(stats, dict) and stats["backend"] == "octree"
    assert "octree" in repr(vol) and "2 voxels" in repr(vol)
    empty = vdbvox.from_coords(np.zeros((0, 3), np.int32), extent=((0, 0, 0), (3, 3, 3)))
    assert len(empty) == 0 and empty.bounds is None


def _rss_kib(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError(field)


def test_coords_of_ten_million_voxels_allocates_one_array():
    # A 216^3 box: 10.08 M voxels, built through from_coords of a cheap pattern.
    n = 216
    vol = vdbvox.generate("box", res=n, half_size=(1.0, 1.0, 1.0), backend="octree")
    assert len(vol) == n**3
    array_kib = n**3 * 3 * 4 / 1024
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets the peak RSS (VmHWM) to the current RSS
    except OSError as e:
        pytest.skip(f"cannot reset the peak RSS here ({e})")
    before = _rss_kib("VmRSS")
    coords = vol.coords()
    peak = _rss_kib("VmHWM")
    assert coords.shape == (n**3, 3) and coords.flags.owndata is False  # NumPy wraps our buffer
    growth = peak - before
    assert growth < 1.15 * array_kib, f"coords() peaked {growth:.0f} KiB over {before} KiB for a {array_kib:.0f} KiB array"
    assert growth > 0.9 * array_kib  # the array itself is there (the measurement works)


def test_vertex_colours_and_textures_colour_the_voxels():
    from conftest import torus_mesh

    vertices, faces = torus_mesh(24, 12)
    red = np.tile(np.array([[250, 10, 10, 255]], np.uint8), (len(vertices), 1))
    coloured = vdbvox.voxelize(vertices, faces, res=32, colors=red)
    assert np.all(coloured.colors() == (250, 10, 10, 255))
    plain = vdbvox.voxelize(vertices, faces, res=32)
    assert np.all(plain.colors() == (200, 200, 200, 255))  # the default mesh colour
    texture = np.zeros((4, 4, 3), np.uint8)
    texture[...] = (20, 200, 40)
    uvs = np.zeros((len(vertices), 2))
    textured = vdbvox.voxelize(vertices, faces, res=32, uvs=uvs, texture=texture)
    assert np.all(textured.colors() == (20, 200, 40, 255))
    assert voxel_set(textured).keys() == voxel_set(plain).keys()
    with pytest.raises(ValueError, match=r"uvs and texture go together"):
        vdbvox.voxelize(vertices, faces, res=8, uvs=uvs)
    with pytest.raises(ValueError, match=r"colors: 3 rows for %d vertices" % len(vertices)):
        vdbvox.voxelize(vertices, faces, res=8, colors=red[:3])


def test_point_clouds_voxelize_from_arrays():
    rng = np.random.default_rng(9)
    points = rng.normal(size=(2000, 3))
    points /= np.linalg.norm(points, axis=1, keepdims=True)  # a unit sphere's surface
    cloud = vdbvox.voxelize(points, res=32)
    assert 0 < len(cloud) < 32**3 // 4
    solid = vdbvox.voxelize(points, res=32, solid=True, normals=points)
    assert len(solid) > 3 * len(cloud)  # the inside is filled
    centre = tuple(int(c) for c in np.mean(solid.coords(), axis=0).round())
    assert solid.get(centre) is not None


def test_read_mesh_pair_voxelizes_and_renders_as_one_argument(torus_obj):
    pair = vdbvox.read_mesh(torus_obj)
    one = vdbvox.voxelize(pair, res=40)
    two = vdbvox.voxelize(*pair, res=40)
    assert len(one) > 0 and voxel_set(one) == voxel_set(two)
    image, _ = vdbvox.render(pair, 48, 32)
    same, _ = vdbvox.render(pair[0], 48, 32, faces=pair[1])
    assert image[..., 3].any() and np.array_equal(image, same)
    # Two points of a cloud stay two rows, not vertices and faces.
    cloud = vdbvox.voxelize((np.zeros(3), np.ones(3)), res=8)
    assert len(cloud) == 2


def test_stored_normals_read_out_and_set_from_arrays(tmp_path):
    """normals() gives the stored normals as arrays (a procedural sphere's are
    radial within the 16-bit encoding's error); set_normals() replaces them,
    and renders and files carry what was set."""
    vol = vdbvox.generate("sphere", res=48, radius=0.6, store_normals=True)
    coords, normals = vol.normals()
    assert coords.dtype == np.int32 and normals.dtype == np.float32
    assert coords.shape == normals.shape == (vol.statistics()["stored_normals"], 3)
    assert 1000 < len(coords) < len(vol)  # the surface's voxels, not the interior's
    occupied = voxel_set(vol)
    assert all(tuple(c) in occupied for c in coords.tolist())
    centres = np.asarray(vol.origin) + (coords + 0.5) * vol.voxel_size
    radial = centres / np.linalg.norm(centres, axis=1)[:, None]
    angle = np.degrees(np.arccos(np.clip((radial * normals).sum(axis=1), -1.0, 1.0)))
    assert angle.max() < 0.7  # base/octahedral.h: kOctahedralMaxErrorDegrees

    original, _ = vdbvox.render(vol, 64, 48, normals="stored")
    # Every surface normal turned to +x, any length: stored unit, within the encoding's error.
    vol.set_normals(coords, np.tile([3.0, 0.0, 0.0], (len(coords), 1)))
    got_coords, got = vol.normals()
    assert set(map(tuple, got_coords.tolist())) == set(map(tuple, coords.tolist()))
    assert np.degrees(np.arccos(np.clip(got[:, 0], -1.0, 1.0))).max() < 0.7
    flat, _ = vdbvox.render(vol, 64, 48, normals="stored")
    covered = original[..., 3] > 0
    assert np.array_equal(flat[..., 3] > 0, covered)  # normals shade; they do not move the surface
    assert np.abs(flat - original)[covered].mean() > 0.05
    vol.save(tmp_path / "flat.mxo")
    again = vdbvox.load(tmp_path / "flat.mxo")
    assert np.array_equal(again.normals()[1], got)
    assert np.array_equal(vdbvox.render(again, 64, 48)[0], flat)
    # The analytic normals set back: the generator's picture again.
    vol.set_normals(coords, radial)
    assert np.abs(vdbvox.render(vol, 64, 48, normals="stored")[0] - original).max() < 0.02

    vol.set_normals(None, None)
    assert len(vol.normals()[0]) == 0 and "stored_normals" not in vol.statistics()


def test_set_normals_refuses_what_it_cannot_store():
    vol = vdbvox.from_coords(np.array([[0, 0, 0], [1, 0, 0]]), extent=((0, 0, 0), (3, 3, 3)))
    with pytest.raises(ValueError, match=r"\(5, 0, 0\) lies outside the volume's extent"):
        vol.set_normals([[0, 0, 0], [5, 0, 0]], [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    with pytest.raises(ValueError, match="not an occupied voxel"):
        vol.set_normals([[0, 0, 0], [1, 1, 0]], [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    with pytest.raises(ValueError, match="row 1 .* has no direction"):
        vol.set_normals([[0, 0, 0], [1, 0, 0]], [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="2 coords but 1 normals"):
        vol.set_normals([[0, 0, 0], [1, 0, 0]], [[0.0, 0.0, 1.0]])
    with pytest.raises(ValueError, match="both coords and normals"):
        vol.set_normals([[0, 0, 0]], None)
    assert len(vol.normals()[0]) == 0  # nothing was half set
