"""docs/PYTHON.md's examples run as they are written (so they cannot rot)."""
import os
import re

import pytest

from conftest import REPO, torus_mesh, write_obj

DOC = REPO / "docs" / "PYTHON.md"


def examples():
    text = DOC.read_text()
    blocks = re.findall(r"^### (.+?)\n.*?^```python\n(.*?)^```", text, re.M | re.S)
    assert len(blocks) >= 4, f"{DOC} lost its examples"
    return blocks


@pytest.fixture()
def example_folder(tmp_path, monkeypatch):
    (tmp_path / "meshes").mkdir()
    for i, (major, minor) in enumerate([(24, 12), (32, 16), (40, 20)]):
        write_obj(tmp_path / "meshes" / f"shape{i}.obj", *torus_mesh(major, minor))
    vertices, faces = torus_mesh(48, 24, 1.0, 0.4)
    write_obj(tmp_path / "bunny.obj", vertices, faces)
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("title,code", examples(), ids=[t for t, _ in examples()])
def test_example_runs(example_folder, title, code):
    exec(compile(code, f"{DOC.name}: {title}", "exec"), {"__name__": "__doc_example__"})
