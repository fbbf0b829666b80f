"""vdbvox.batch on Ray (ctest label ray): a local 2-CPU cluster runs the
CLI's jobs with the CLI's bytes and records; a worker killed mid-job has its
job retried elsewhere, nothing lost and nothing left half-written; turntable
frames from per-worker cached volumes.  Skips when Ray is not installed."""
import os

import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed here (scripts/python-env.sh installs it from PyPI "
                                        "when it can; 'pip install ray' into build/venv)")

import vdbvox  # noqa: E402
import vdbvox.batch  # noqa: E402
from conftest import (batch_lines, comparable, run_cli, shared_file, shared_meshes, torus_mesh,  # noqa: E402
                      write_manifest, write_obj)


@pytest.fixture(scope="module")
def cluster():
    """A local cluster of 2 CPUs for the module's tests (the CI machine's cores)."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, object_store_memory=100 * 1024 * 1024)
    yield
    ray.shutdown()


def test_ray_gives_the_bytes_and_lines_of_the_cli(tmp_path, cluster):
    meshes = shared_meshes(50)
    jobs = [{"input": m, "output": f"out/{i}.binvox", "res": 32} for i, m in enumerate(meshes)]
    for side in ("cli", "ray"):
        (tmp_path / side).mkdir()
        write_manifest(tmp_path / side / "jobs.jsonl", jobs)
    cli = batch_lines(run_cli("batch", "--manifest", tmp_path / "cli" / "jobs.jsonl", check=False).stdout)[:-1]
    result = vdbvox.batch.run(tmp_path / "ray" / "jobs.jsonl", ray=True, chunk=4)
    assert result.summary["runner"] == "ray" and result.summary["jobs"] == 50
    assert [comparable(line) for line in result.lines] == [comparable(line) for line in cli]
    assert all(line["worker"] for line in result.lines)
    for line in result.lines:
        if line["status"] == "ok":
            name = os.path.basename(line["output"])
            assert (tmp_path / "ray" / "out" / name).read_bytes() == (tmp_path / "cli" / "out" / name).read_bytes()
    # The CLI skips what Ray did.
    again = batch_lines(run_cli("batch", "--manifest", tmp_path / "ray" / "jobs.jsonl", check=False).stdout)
    assert again[-1]["skipped"] == result.summary["ok"] and again[-1]["ok"] == 0


def test_a_killed_worker_has_its_job_retried_and_nothing_is_lost(tmp_path, cluster, monkeypatch):
    bunny = str(shared_file("meshes", "stanford", "bunny", "bun_zipper.ply"))
    # Jobs long enough (a solid bunny at 150-160^3: ~0.3 s on one thread) for a kill at 0.1 s to land mid-job.
    jobs = [{"input": bunny, "output": f"out/bunny{r}.mxo", "res": r, "solid": "winding"} for r in (150, 160)]
    (tmp_path / "cli").mkdir()
    write_manifest(tmp_path / "cli" / "jobs.jsonl", jobs)
    write_manifest(tmp_path / "jobs.jsonl", jobs)
    run_cli("batch", "--manifest", tmp_path / "cli" / "jobs.jsonl")
    marker = tmp_path / "killed.pid"
    monkeypatch.setenv(vdbvox.batch.FAULT_KILL_WORKER, f"{marker}:0.1")
    result = vdbvox.batch.run(tmp_path / "jobs.jsonl", ray=True, retries=2)
    assert marker.exists(), "a worker claimed the kill"
    killed = int(marker.read_text())
    with pytest.raises(ProcessLookupError):
        os.kill(killed, 0)  # it is gone
    assert result.summary["failed"] == 0 and result.exit_code == 0, result.lines
    for line in result.lines:
        # Killed before its output: redone (ok); killed after: its record makes the retry a skip.
        assert line["status"] in ("ok", "skipped"), line
        assert not line["worker"].endswith(f":{killed}"), "the job's line is from the retry"
        name = os.path.basename(line["output"])
        assert (tmp_path / "out" / name).read_bytes() == (tmp_path / "cli" / "out" / name).read_bytes()
    leftovers = [p.name for p in (tmp_path / "out").iterdir() if not p.name.endswith((".mxo", ".vdbvox-job"))]
    assert leftovers == [], "no temporary file outlives the kill"


def test_turntable_frames_on_ray_match_the_cli(tmp_path, cluster):
    mesh = tmp_path / "torus.obj"
    write_obj(mesh, *torus_mesh())
    run_cli("batch", "--turntable", mesh, "--res", "48", "--frames", "6", "--size", "40x30", "-o", tmp_path / "cli")
    result = vdbvox.batch.run(turntable=mesh, output=tmp_path / "ray", frames=6, res=48, view={"size": "40x30"},
                              ray=True, chunk=3)
    assert result.summary["ok"] == 6 and result.summary["gif"]
    for name in [f"frame_{f:04d}.png" for f in range(6)] + ["frame.gif"]:
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_shards_on_ray_are_the_cli_shards(tmp_path, cluster):
    (tmp_path / "in").mkdir()
    for i in range(5):
        write_obj(tmp_path / "in" / f"t{i}.obj", *torus_mesh(10 + 2 * i, 6))
    glob, template = str(tmp_path / "in" / "*.obj"), str(tmp_path / "out" / "{stem}.vxd")
    cli = batch_lines(run_cli("batch", "--glob", glob, "--output", template, "--res", "12", "--shard", "1/2").stdout)
    result = vdbvox.batch.run(glob=glob, output=template, res=12, ray=True)
    skipped = {line["input"] for line in result.lines if line["status"] == "skipped"}
    assert skipped == {line["input"] for line in cli[:-1]}
    assert result.summary["ok"] == 5 - len(skipped)
