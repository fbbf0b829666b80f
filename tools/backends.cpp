// backends.cpp — the backends and file formats this build links, registered
// in one place.  Dense is built into the volume registry; each further
// backend or format adds one line here.
#include "backends.h"

#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/formats/binvox.h"
#include "vdbvox/formats/magicavoxel.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/vdb/vdb_volume.h"
#include "vdbvox/volume/registry.h"

namespace vdbvox {

void registerAllBackends()
{
    BackendRegistry& registry = BackendRegistry::global(); // dense registers itself
    // In the order the registry lists them in messages (dense is first).
    registerBinvoxFormat(registry);
    registerMagicaVoxelFormat(registry);
    registerOctreeBackend(registry);
    registerDagBackend(registry);
    registerVdbBackend(registry);
}

} // namespace vdbvox
