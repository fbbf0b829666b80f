#!/usr/bin/env bash
# scripts/python-env.sh — the virtual environment the Python module is built
# and tested in: build/venv (VDBVOX_VENV overrides), made with Debian's
# python3 (3.11, the supported interpreter), holding python/requirements-test.txt
# (and, when it installs, python/requirements-ray.txt)
# from PyPI and a .pth file that puts the build tree's package (build/python)
# on its path, so `build/venv/bin/python -c "import vdbvox"` imports what the
# build made.  Idempotent: pip runs only when the requirements changed.
# Prints the venv's python on stdout.
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${VDBVOX_BUILD_DIR:-$repo_root/build}"
venv="${VDBVOX_VENV:-$build_dir/venv}"
requirements="$repo_root/python/requirements-test.txt"
interpreter="${VDBVOX_PYTHON_INTERPRETER:-/usr/bin/python3}"
[ -x "$interpreter" ] || interpreter="$(command -v python3)"

mkdir -p "$build_dir"
if [ ! -x "$venv/bin/python" ]; then
  echo "python-env: making $venv with $("$interpreter" --version 2>&1)" >&2
  "$interpreter" -m venv "$venv" >&2
fi
stamp="$venv/.vdbvox-requirements"
if ! cmp -s "$requirements" "$stamp"; then
  echo "python-env: installing $(grep -v '^#' "$requirements" | tr '\n' ' ')" >&2
  "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$requirements" >&2
  cp "$requirements" "$stamp"
fi
# Ray is optional (vdbvox.batch runs in-process without it): a failed install
# is reported, and the Ray tests skip saying why.
ray_requirements="$repo_root/python/requirements-ray.txt"
ray_stamp="$venv/.vdbvox-requirements-ray"
if ! cmp -s "$ray_requirements" "$ray_stamp"; then
  echo "python-env: installing Ray (optional)" >&2
  if "$venv/bin/python" -m pip install -q --disable-pip-version-check -r "$ray_requirements" >&2; then
    cp "$ray_requirements" "$ray_stamp"
  else
    echo "python-env: warning: Ray did not install; vdbvox.batch runs in-process only and the Ray tests skip" >&2
  fi
fi
site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
echo "$build_dir/python" > "$site/vdbvox-build-tree.pth"
echo "$venv/bin/python"
