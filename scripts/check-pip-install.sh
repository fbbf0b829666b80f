#!/usr/bin/env bash
# scripts/check-pip-install.sh — what a Python user does, checked end to end:
# a clean clone of this checkout's HEAD, a fresh venv made with Debian's
# python3, `pip install .` (scikit-build-core builds the module from the
# CMake project), then the pytest suite run against the *installed* package
# from outside the source tree (no PYTHONPATH: the wheel's module, stub and
# image plugin must all be where the package looks for them).  ~10-15 min on
# 2 cores (ccache shortens a rerun); ctest label `install`, outside the
# default run.  Usage: scripts/check-pip-install.sh [VDBVOX_EXE]
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe="${1:-$repo_root/build/bin/vdbvox}"
work="$(mktemp -d /tmp/vdbvox-pip.XXXXXX)"
trap 'rm -rf "$work"' EXIT
git clone -q "$repo_root" "$work/src"
/usr/bin/python3 -m venv "$work/venv"
"$work/venv/bin/pip" install -q --disable-pip-version-check "$work/src"
"$work/venv/bin/pip" install -q --disable-pip-version-check pytest trimesh
cd "$work"
"$work/venv/bin/python" - <<'PY'
import os, vdbvox
where = os.path.dirname(vdbvox.__file__)
print("installed:", where, sorted(os.listdir(where)))
assert "site-packages" in where
for f in ("_vdbvox.pyi", "py.typed", "libvdbvox_image_io.so"):
    assert f in os.listdir(where), f + " is missing from the wheel"
PY
cp -r "$work/src/python/tests" "$work/tests"
VDBVOX_EXE="$exe" VDBVOX_SOURCE_DIR="$work/src" VDBVOX_SHARED_DATA_DIR="$repo_root/../shared/data" \
  PYTHONDONTWRITEBYTECODE=1 "$work/venv/bin/python" -m pytest -q -p no:cacheprovider "$work/tests"
