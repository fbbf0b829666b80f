// binvox.h — the .binvox format (Patrick Min's binvox; the ML datasets'
// occupancy grids): read into any backend, write from any volume.
//
// Runs on: host.  Thread-compatible (no shared state).
// Layout (exactly per the format): text header "#binvox 1", "dim D D D",
// "translate tx ty tz", "scale s", "data", then (value, count) byte pairs,
// count 1..255, runs crossing rows, voxel order y fastest, then z, then x.
// World: voxel i spans translate + [i, i+1) * scale / D.
#pragma once

#include "vdbvox/volume/registry.h"
#include "vdbvox/volume/volume.h"

#include <memory>
#include <string>

namespace vdbvox {

/// Colour given to occupied binvox voxels (the format stores occupancy only).
constexpr Rgba8 kBinvoxColour = Rgba8(200, 200, 200, 255);
/// Largest grid edge read or written (a 1024^3 occupancy grid is 128 MiB of bits).
constexpr int kBinvoxMaxDim = 1024;

/// Reads a .binvox into a volume of `backend` (cube extent [0, D)^3).
/// Throws vdbvox::Error naming the file and the line or byte at fault.
std::unique_ptr<Volume> readBinvox(const std::string& path, const BackendEntry& backend);
/// True when the file starts with "#binvox".
bool isBinvoxFile(const std::string& path);
/// Writes the active voxels of `volume` as occupancy over the cube spanned by
/// its extent (edge = the longest extent axis); atomic.
void writeBinvox(const Volume& volume, const std::string& path);
/// Adds the "binvox" entry (.binvox, read into the octree backend when it is
/// registered, else dense) to `registry`.
void registerBinvoxFormat(BackendRegistry& registry);

} // namespace vdbvox
