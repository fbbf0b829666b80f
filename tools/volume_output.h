// volume_output.h — a volume written to a voxel file: which backend the file
// needs, the conversion into it and the write.  `convert`, `generate` and the
// Python module's Volume.save() go through these, so one volume and one file
// name give the same bytes from every front end.  Runs on: host.
#pragma once

#include "vdbvox/base/memory_budget.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/volume/registry.h"

#include <memory>
#include <string>

namespace vdbvox::cli {

/// The entry a voxel file is written through: `backendFlag` when given
/// (refused when the extension belongs to another backend), else the one the
/// extension names; .nvdb is the vdb backend's NanoVDB grid.
const BackendEntry& outputBackend(const std::string& path, const std::string& backendFlag);

/// `volume` in the storage backend of `target`: null when it is there
/// already, else a converted copy (its bytes checked against `budget` first;
/// build_ms goes to `stages`).  Throws when `volume` read its bytes from a
/// mapped file another program shrank meanwhile (Volume::requireSourceIntact).
std::unique_ptr<Volume> convertForOutput(const Volume& volume, const BackendEntry& target, const MemoryBudget& budget,
                                         Statistics& stages);

/// Writes `volume` (already in target's storage backend) to `path`
/// atomically; save_ms goes to `stages`.
void writeVolumeFile(const Volume& volume, const BackendEntry& target, const std::string& path, Statistics& stages);

} // namespace vdbvox::cli
