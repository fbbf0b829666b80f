#!/usr/bin/env bash
# readme_images.sh — regenerates the pictures README.md shows, from the
# meshes in ../shared/data, with the tool this checkout built.
#
# docs/images/compare_bunny_512.png: `vdbvox compare` of bun_zipper.ply
# (Embree on the polygons, left) and its 512^3 octree with stored normals
# (right), 640x480 each, --spp 4 on both sides; the PSNR figures it prints go
# into the README's caption.
# Usage: scripts/readme_images.sh [BUILD_DIR] [SHARED_DATA_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
data="${2:-$root/../shared/data}"
vdbvox="$build/bin/vdbvox"
bunny="$data/meshes/stanford/bunny/bun_zipper.ply"
[ -x "$vdbvox" ] || { echo "readme_images: $vdbvox is not built (run scripts/setup.sh)" >&2; exit 1; }
[ -f "$bunny" ] || { echo "readme_images: $bunny is not present" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$root/docs/images"
"$vdbvox" convert "$bunny" "$work/bunny.mxo" --res 512 --store-normals > /dev/null
"$vdbvox" compare "$bunny" "$work/bunny.mxo" -o "$root/docs/images/compare_bunny_512.png" --size 640x480 --spp 4 \
  | grep -E "psnr_db|silhouette_pixels|b_normals"
