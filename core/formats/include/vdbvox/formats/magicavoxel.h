// magicavoxel.h — MagicaVoxel .vox read and write (SIZE/XYZI/RGBA chunks).
//
// Runs on: host.  Thread-compatible.
// Reading: every model of the file (PACK or several SIZE/XYZI pairs), placed
// side by side along x with one empty voxel between them; the palette from
// RGBA, else MagicaVoxel's default palette; every other chunk (scene graph,
// materials, layers, notes) skipped by its declared size, after checking that
// size against the bytes that remain.  MagicaVoxel is z-up; voxels map to
// vdbvox's y-up right-handed frame as (x, z, sizeY - 1 - y).  Voxel size 1.
// Writing: one model of at most 256^3 voxels with an RGBA palette of at most
// 255 colours (more colours are mapped to the nearest of the 255 most common).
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
