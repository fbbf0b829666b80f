// backends.h — registers every backend linked into this program (host).
// Used by the vdbvox executable, the tests and the benchmarks, so that all of
// them see the same registry.
#pragma once

namespace vdbvox {

/// Adds every linked backend to BackendRegistry::global(); idempotent.
void registerAllBackends();

} // namespace vdbvox
