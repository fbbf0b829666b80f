// backends.cpp — the backends this executable links, registered at start-up.
// Dense is built into core's registry; each further backend adds one line here.
#include "commands.h"

#include "vdbvox/registry.h"

namespace vdbvox::cli {

void registerBackends()
{
    BackendRegistry::global(); // dense
}

} // namespace vdbvox::cli
