#!/usr/bin/env bash
# scripts/format.sh — the project's C++/CUDA formatting (.clang-format).
#
#   scripts/format.sh            reformat every C++/CUDA file of the checkout in place
#   scripts/format.sh --check    change nothing; list the files that differ and
#                                exit 1 if any does (run by scripts/test.sh
#                                before the build)
#   scripts/format.sh FILE...    reformat just these files
#
# The files are the ones git knows (tracked, or untracked and not ignored), so
# build folders and third-party data never count.  The formatter is Debian
# 12's clang-format 14 (installed by scripts/setup.sh): other versions lay
# some constructs out differently, so the check insists on that one.
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

formatter=""
for candidate in clang-format-14 clang-format; do
  if command -v "$candidate" >/dev/null 2>&1 && "$candidate" --version | grep -q 'version 14\.'; then
    formatter="$candidate"
    break
  fi
done
if [ -z "$formatter" ]; then
  echo "format: clang-format 14 is not installed (scripts/setup.sh installs it: apt-get install clang-format)" >&2
  exit 2
fi

check=0
if [ "${1:-}" = "--check" ]; then
  check=1
  shift
fi
if [ $# -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- \
    '*.h' '*.hpp' '*.cpp' '*.cu' '*.cuh' | while read -r f; do [ -f "$f" ] && echo "$f"; done)
fi
[ ${#files[@]} -gt 0 ] || exit 0

if [ "$check" = 0 ]; then
  "$formatter" -i --style=file "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  if ! "$formatter" --style=file --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "format: ${#bad[@]} file(s) differ from .clang-format; run scripts/format.sh to fix:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "format: ${#files[@]} files match .clang-format"
