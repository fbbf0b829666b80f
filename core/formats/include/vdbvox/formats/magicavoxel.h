// formats/magicavoxel.h — MagicaVoxel .vox scenes, read and written.
//
// Runs on: host.  Thread-compatible.
// Reading: the models the scene graph (nTRN / nGRP / nSHP) places, with their
// translations and rotations (an animated shape: its first frame; hidden
// nodes: left out), assembled into one volume whose extent is the box of
// every placed model; files without a scene graph (PACK, or several
// SIZE/XYZI pairs) side by side along x with one empty voxel between them.
// The palette from RGBA, else MagicaVoxel's default palette; every other
// chunk (materials, layers, cameras, notes) skipped by its declared size,
// after checking that size against the bytes that remain.  MagicaVoxel is
// z-up; voxels map to vdbvox's y-up right-handed frame as (x, z, top - y).
// Voxel size 1.
// Writing: the volume's extent cut into models of at most 256^3 (MagicaVoxel
// addresses a model's voxels with bytes), every tile a model — empty ones too,
// so the scene's box is the extent — each placed by a transform node under
// one group; an RGBA palette of at most 255 colours (more colours are mapped
// to the nearest of the 255 most common).
#pragma once

#include "vdbvox/volume/registry.h"
#include "vdbvox/volume/volume.h"

#include <memory>
#include <string>

namespace vdbvox {

std::unique_ptr<Volume> readMagicaVoxel(const std::string& path, const BackendEntry& backend);
bool isMagicaVoxelFile(const std::string& path);
void writeMagicaVoxel(const Volume& volume, const std::string& path);
/// Adds the "vox" entry (.vox, read into the octree backend when it is
/// registered, else dense) to `registry`.
void registerMagicaVoxelFormat(BackendRegistry& registry);

/// MagicaVoxel's default palette entry for colour index 0..255 (0 = empty).
Rgba8 magicaVoxelDefaultColour(int index);

} // namespace vdbvox
