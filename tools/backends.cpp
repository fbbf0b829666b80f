// backends.cpp — the backends this build links, registered in one place.
// Dense is built into core's registry; each further backend adds one line here.
#include "backends.h"

#include "vdbvox/octree_volume.h"
#include "vdbvox/registry.h"
#include "vdbvox/vdb_volume.h"

namespace vdbvox {

void registerAllBackends()
{
    BackendRegistry& registry = BackendRegistry::global(); // dense registers itself
    registerOctreeBackend(registry);
    registerVdbBackend(registry);
}

} // namespace vdbvox
