"""vdbvox.batch in this process (no Ray): the CLI's jobs, bytes, lines and
records, so a batch begun by `vdbvox batch` is finished by Python and back;
turntables frame for frame; the module's command line and its exit codes."""
import json
import os
import subprocess
import sys

import pytest

import vdbvox
import vdbvox.batch
from conftest import batch_lines, cli_path, comparable, run_cli, shared_meshes, torus_mesh, write_manifest, write_obj


def test_a_manifest_gives_the_bytes_and_lines_of_the_cli(tmp_path):
    meshes = shared_meshes(50)
    jobs = [{"input": m, "output": f"out/{i}.binvox", "res": 32} for i, m in enumerate(meshes)]
    for side in ("cli", "py"):
        (tmp_path / side).mkdir()
        write_manifest(tmp_path / side / "jobs.jsonl", jobs)
    proc = subprocess.run([cli_path(), "batch", "--manifest", "jobs.jsonl", "--jobs", "2"], cwd=tmp_path / "cli",
                          capture_output=True, text=True)
    expected = sorted(batch_lines(proc.stdout)[:-1], key=lambda line: line["index"])
    seen = []
    result = vdbvox.batch.run(tmp_path / "py" / "jobs.jsonl", jobs=2, on_line=seen.append)
    assert [line["index"] for line in seen] == list(range(50)), "on_line is called in job order"
    assert seen == result.lines
    assert [comparable(line) for line in result.lines] == [comparable(line) for line in expected]
    failed = [line for line in result.lines if line["status"] == "failed"]
    assert failed, "the spread includes meshes that fail (a PLY with a face index of -1)"
    assert result.summary["failed"] == len(failed) and result.summary["ok"] == 50 - len(failed)
    assert result.exit_code == proc.returncode == vdbvox.batch.EXIT_SOME_FAILED
    for line in result.lines:
        name = os.path.basename(line["output"])
        py_out, cli_out = tmp_path / "py" / "out" / name, tmp_path / "cli" / "out" / name
        if line["status"] == "ok":
            assert py_out.read_bytes() == cli_out.read_bytes(), name
        else:
            assert not py_out.exists() and not cli_out.exists()
            assert line["error"].startswith(line["input"])


@pytest.fixture()
def tori(tmp_path):
    """Six small meshes (tori of different shapes) in tmp_path/in."""
    (tmp_path / "in").mkdir()
    for i in range(6):
        write_obj(tmp_path / "in" / f"t{i}.obj", *torus_mesh(12 + 2 * i, 8, 1.0, 0.2 + 0.05 * i))
    return tmp_path


def test_records_are_shared_with_the_cli_both_ways(tori):
    glob, template = str(tori / "in" / "*.obj"), str(tori / "out" / "{stem}.mxo")
    # A job's shard is its key (a hash of its paths, tmp_path's among them)
    # modulo N, so a given split can hold all six jobs or none (0/2: one run
    # in 32): take the first split that holds some.
    keys = [job["key"] for job in vdbvox.batch.plan(glob=glob, output=template, res=24)]
    shard = next(f"{i}/{n}" for n in range(2, 7) for i in range(n) if 0 < sum(k % n == i for k in keys) < 6)
    first = batch_lines(run_cli("batch", "--glob", glob, "--output", template, "--res", "24", "--shard", shard).stdout)
    done_by_cli = {line["input"] for line in first[:-1]}
    assert 0 < len(done_by_cli) < 6, f"shard {shard} holds some of the six jobs"
    result = vdbvox.batch.run(glob=glob, output=template, res=24)
    for line in result.lines:
        assert line["status"] == ("skipped" if line["input"] in done_by_cli else "ok"), line
    again = batch_lines(run_cli("batch", "--glob", glob, "--output", template, "--res", "24").stdout)
    assert [line["status"] for line in again[:-1]] == ["skipped"] * 6
    # Other options are another job: nothing skipped.
    assert vdbvox.batch.run(glob=glob, output=template, res=20).summary["ok"] == 6
    # store_normals is one of them, and the files then carry the normals.
    assert vdbvox.batch.run(glob=glob, output=template, res=20, store_normals=True).summary["ok"] == 6
    assert vdbvox.load(tori / "out" / "t0.mxo").statistics()["stored_normals"] > 100
    # The shards of Python's planner are the CLI's.
    for s in range(3):
        cli_slice = batch_lines(run_cli("batch", "--glob", glob, "--output", template, "--res", "20",
                                        "--shard", f"{s}/3").stdout)[:-1]
        py_slice = vdbvox.batch.plan(glob=glob, output=template, res=20, shard=f"{s}/3")
        assert sorted(line["input"] for line in cli_slice) == sorted(job["input"] for job in py_slice)


def test_a_turntable_gives_the_frames_and_gif_of_the_cli(tmp_path, torus_obj):
    volume = tmp_path / "torus.mxo"
    vdbvox.voxelize_file(torus_obj, res=40).save(volume)
    run_cli("batch", "--turntable", volume, "--frames", "5", "--size", "48x32", "--shadows", "-o", tmp_path / "cli")
    result = vdbvox.batch.run(turntable=volume, output=tmp_path / "py", frames=5, jobs=2,
                              view={"size": "48x32", "shadows": True})
    assert result.exit_code == 0 and result.summary["ok"] == 5
    assert result.summary["gif"] == str(tmp_path / "py" / "frame.gif")
    assert [line["frame"] for line in result.lines] == [0, 1, 2, 3, 4]
    for name in [f"frame_{f:04d}.png" for f in range(5)] + ["frame.gif"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    image = vdbvox.read_image(tmp_path / "py" / "frame_0002.png")
    assert image.shape == (32, 48, 4) and image[..., 3].max() > 0, "the torus is in the picture"
    # The defaults are the CLI's (the planner is the same code): 36 frames of 640x360.
    default = vdbvox.batch.plan(turntable=volume, output=tmp_path / "d")
    assert len(default) == 36 and default[0]["view"]["size"] == "640x360"
    # The CLI's records: a rerun there renders nothing.
    rerun = batch_lines(run_cli("batch", "--turntable", volume, "--frames", "5", "--size", "48x32", "--shadows",
                                "-o", tmp_path / "py").stdout)
    assert rerun[-1]["skipped"] == 5


def test_the_module_command_line(tmp_path, tori):
    good = {"input": str(tori / "in" / "t0.obj"), "output": "out/good.vxd", "res": 16}
    bad = {"input": str(tori / "in" / "missing.obj"), "output": "out/bad.vxd"}
    write_manifest(tmp_path / "jobs.jsonl", [good, bad])
    env = dict(os.environ)

    def module(*args):
        return subprocess.run([sys.executable, "-m", "vdbvox.batch", *map(str, args)], capture_output=True,
                              text=True, env=env)

    proc = module(tmp_path / "jobs.jsonl")
    assert proc.returncode == vdbvox.batch.EXIT_SOME_FAILED, proc.stderr
    lines = batch_lines(proc.stdout)
    assert [line["status"] for line in lines[:-1]] == ["ok", "failed"]
    assert "missing.obj" in lines[1]["error"] and lines[1]["retryable"] is False
    assert lines[-1]["summary"] is True and lines[-1]["runner"] == "local"
    assert "1 of 2 jobs failed" in proc.stderr
    assert (tmp_path / "out" / "good.vxd").exists()
    # --store-normals, as the C++ tool's batch takes it: the outputs carry them.
    proc = module("--glob", tori / "in" / "t1.obj", "-o", tmp_path / "n" / "{stem}.mxo", "--res", 24,
                  "--store-normals")
    assert proc.returncode == 0, proc.stderr
    assert vdbvox.load(tmp_path / "n" / "t1.mxo").statistics()["stored_normals"] > 100
    proc = module(tmp_path / "jobs.jsonl", "--frames", "3")
    assert proc.returncode == 2 and "--frames: only for --turntable" in proc.stderr
    proc = module(tmp_path / "nothing.jsonl")
    assert proc.returncode == 1 and "nothing.jsonl: cannot open the manifest" in proc.stderr
    (tmp_path / "broken.jsonl").write_text(json.dumps(good) + "\n{\"input\": 3}\n")
    proc = module(tmp_path / "broken.jsonl")
    assert proc.returncode == 1 and "broken.jsonl:2: a value has the wrong type" in proc.stderr


def test_fail_fast_and_request_mistakes(tori):
    glob = str(tori / "in" / "*.obj")
    (tori / "in" / "t0.obj").write_text("v 0 0 0\nf 1 2 3\n")  # the first job in order fails
    result = vdbvox.batch.run(glob=glob, output=str(tori / "out" / "{stem}.mxo"), res=16, fail_fast=True)
    assert result.lines[0]["status"] == "failed"
    assert result.summary["not_run"] == 5 and result.exit_code == vdbvox.batch.EXIT_SOME_FAILED
    with pytest.raises(ValueError, match="give one of"):
        vdbvox.batch.run(tori / "x.jsonl", glob=glob)
    with pytest.raises(ValueError, match="needs output="):
        vdbvox.batch.run(glob=glob)
    with pytest.raises(TypeError, match="unknown conversion options"):
        vdbvox.batch.run(glob=glob, output="o/{stem}.mxo", resolution=4)
    with pytest.raises(ValueError, match="--shard: expected i/N"):
        vdbvox.batch.plan(glob=glob, output="o/{stem}.mxo", shard="2/2")
    with pytest.raises(ValueError, match="unknown key \"sise\""):
        vdbvox.batch.plan(turntable=tori / "in" / "t1.obj", output=tori / "f", view={"sise": "2x2"})
