// volume_output.cpp — voxel files written the same way by every front end (host).
#include "volume_output.h"
#include "cli_util.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/vdb/vdb_volume.h"

namespace vdbvox::cli {

namespace {
bool isNanoVdbPath(const std::string& path)
{
    return lowerExtension(path) == ".nvdb";
}
} // namespace

const BackendEntry& outputBackend(const std::string& path, const std::string& backendFlag)
{
    const BackendRegistry& registry = BackendRegistry::global();
    if (isNanoVdbPath(path)) {
        const BackendEntry& vdb = registry.require(backendFlag.empty() ? std::string(VdbVolume::kName) : backendFlag);
        if (vdb.name != VdbVolume::kName)
            throw UsageError(".nvdb files hold NanoVDB grids: use --backend vdb (or leave it out)");
        return vdb;
    }
    const BackendEntry& target = chooseBackend(backendFlag, path);
    const BackendEntry* byExtension = registry.byExtension(path);
    if (!backendFlag.empty() && byExtension && byExtension->name != target.name)
        throw UsageError(path + ": the extension belongs to the '" + byExtension->name + "' backend, not '" +
                         target.name + "'");
    return target;
}

std::unique_ptr<Volume> convertForOutput(const Volume& volume, const BackendEntry& target, const MemoryBudget& budget,
                                         Statistics& stages)
{
    if (storageBackend(target).name == volume.backendName()) return nullptr;
    budget.require(target.estimateBytes(volume.extent(), volume.activeVoxelCount()),
                   "converting to the " + target.name + " backend");
    Stopwatch sw;
    auto converted = convertVolume(volume, target);
    converted->activeVoxelCount(); // completes deferred builds inside the timing
    stages.add("build_ms", sw.milliseconds());
    volume.requireSourceIntact(); // the copy was read from a mapping that may have shrunk meanwhile
    return converted;
}

void writeVolumeFile(const Volume& volume, const BackendEntry& target, const std::string& path, Statistics& stages)
{
    Stopwatch sw;
    // .nvdb through the format's own entry (outputBackend gave the vdb
    // backend to build in), as every other file format: it writes the
    // NanoVDB grid and notes the stored normals the file leaves out.
    saveAs(isNanoVdbPath(path) ? BackendRegistry::global().require("nanovdb") : target, volume, path);
    stages.add("save_ms", sw.milliseconds());
}

} // namespace vdbvox::cli
