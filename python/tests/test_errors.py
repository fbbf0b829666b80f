"""Bad input raises the right exception with the CLI's own sentence."""
import numpy as np
import pytest

import vdbvox
from conftest import run_cli


def cli_error(*args):
    proc = run_cli(*args, check=False)
    assert proc.returncode != 0
    return proc.stderr


def assert_same_sentence(exc, stderr):
    message = str(exc.value)
    assert message, "an exception without a message"
    assert message in stderr, f"the CLI says:\n{stderr}\nPython says:\n{message}"


def test_missing_file_is_file_not_found_with_the_cli_sentence(tmp_path):
    missing = tmp_path / "nothing.mxo"
    with pytest.raises(FileNotFoundError) as exc:
        vdbvox.load(missing)
    assert str(exc.value) == f"{missing}: no such file"
    assert_same_sentence(exc, cli_error("info", missing))
    with pytest.raises(FileNotFoundError):
        vdbvox.voxelize_file(tmp_path / "nothing.obj")


def test_damaged_file_is_value_error_with_the_cli_sentence(tmp_path, torus_obj):
    good = tmp_path / "good.mxo"
    vdbvox.voxelize_file(torus_obj, res=32).save(good)
    damaged = tmp_path / "damaged.mxo"
    damaged.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    with pytest.raises(ValueError) as exc:
        vdbvox.load(damaged)
    assert "damaged.mxo" in str(exc.value)
    assert_same_sentence(exc, cli_error("info", damaged))


def test_bad_obj_line_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n")
    with pytest.raises(ValueError, match=r"bad.obj:4") as exc:
        vdbvox.voxelize_file(bad, res=16)
    assert_same_sentence(exc, cli_error("convert", bad, tmp_path / "out.mxo", "--res", 16))


def test_exact_solid_of_an_open_mesh_is_refused_as_the_cli_refuses(tmp_path, torus):
    vertices, faces = torus
    open_faces = faces[: len(faces) - 4]  # a hole
    from conftest import write_obj

    path = tmp_path / "open.obj"
    write_obj(path, vertices, open_faces)
    with pytest.raises(ValueError, match=r"--solid=exact has no inside to fill") as exc:
        vdbvox.voxelize_file(path, res=32, solid="exact")
    assert_same_sentence(exc, cli_error("convert", path, tmp_path / "o.mxo", "--res", 32, "--solid=exact"))
    filled = vdbvox.voxelize(vertices, open_faces, res=32, solid=True)
    assert filled.stages["solid_method"] == "winding"


def test_argument_errors_are_value_errors():
    v = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"solid: expected True, False, 'auto', 'exact' or 'winding', got 'full'"):
        vdbvox.voxelize(v, [[0, 1, 2]], solid="full")
    with pytest.raises(ValueError, match=r"give res or voxel_size, not both"):
        vdbvox.voxelize(v, [[0, 1, 2]], res=8, voxel_size=0.1)
    with pytest.raises(ValueError, match=r"faces\[0, 2\] = 3 is out of range \(3 vertices: indices are 0..2\)"):
        vdbvox.voxelize(v, [[0, 1, 3]])
    with pytest.raises(ValueError, match=r"vertices: expected float32 or float64, got an array of dtype int64"):
        vdbvox.voxelize(np.zeros((3, 3), np.int64), [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"faces: expected an integer dtype.*float64.*astype\(numpy.int64\)"):
        vdbvox.voxelize(v, np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match=r"vertices\[1, 0\] is nan: every value must be finite"):
        vdbvox.voxelize(np.array([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]]), [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"unknown backend 'sparse'|'sparse'"):
        vdbvox.generate("sphere", res=8, backend="sparse")
    with pytest.raises(ValueError, match=r"radius"):
        vdbvox.generate("sphere", res=8, radius=-1)


def test_render_errors_match_the_cli(tmp_path, torus_obj):
    vol = vdbvox.voxelize_file(torus_obj, res=16)
    path = tmp_path / "t.mxo"
    vol.save(path)
    with pytest.raises(ValueError) as exc:
        vdbvox.render(vol, 8, 8, device="cuda")
    assert str(exc.value).startswith("--device cuda: ")
    assert_same_sentence(exc, cli_error("render", path, "-o", tmp_path / "x.png", "--device", "cuda"))
    with pytest.raises(ValueError) as exc:
        vdbvox.render(vol, 8, 8, mode="glow")
    assert_same_sentence(exc, cli_error("render", path, "-o", tmp_path / "x.png", "--mode", "glow"))
    with pytest.raises(ValueError, match=r"write_image: expected float32 or float64"):
        vdbvox.write_image(tmp_path / "x.png", np.zeros((4, 4, 4), np.uint8))


def test_a_failed_save_leaves_no_file_and_keeps_the_old_one(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"does not exist"):
        vdbvox.from_coords([[0, 0, 0]]).save(tmp_path / "no" / "such" / "dir.mxo")
    target = tmp_path / "keep.binvox"
    target.write_bytes(b"old contents")
    huge = vdbvox.from_coords([[0, 0, 0], [999, 0, 0]])  # binvox is a dense 1000^3 cube: over the budget
    vdbvox.set_memory_limit("64M")
    try:
        with pytest.raises(MemoryError, match=r"more than the memory limit of 64.0 MiB"):
            huge.save(target)
    finally:
        vdbvox.set_memory_limit(None)
    assert target.read_bytes() == b"old contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.binvox"]


def test_memory_limit_raises_memory_error_before_allocating():
    vol = vdbvox.from_coords([[0, 0, 0]], extent=((0, 0, 0), (2047, 2047, 2047)))
    vdbvox.set_memory_limit(1 << 30)
    try:
        assert vdbvox.memory_limit() == 1 << 30
        with pytest.raises(MemoryError, match=r"to_dense: a 2048x2048x2048 array would need 8.00 GiB"):
            vol.to_dense()
    finally:
        vdbvox.set_memory_limit(None)
    assert vdbvox.memory_limit() > 1 << 30
