// mesh/orientation.h — a triangle soup made ready for the winding number:
// welded, without duplicate faces, every patch facing out.
//
// Runs on: host (TBB for the per-patch ray votes).  A pure function of the mesh.
//
// The winding number tolerates holes, cracks and non-manifold edges, but not
// flipped faces: a patch wound the wrong way subtracts where it should add.
// The repair works in two steps, both our own (CGAL's soup orientation
// would duplicate vertices at every non-manifold edge and says nothing about
// which way a patch should face):
//  1. Patches: triangles joined across manifold edges (used by exactly two
//     triangles) are made consistent with each other by a breadth-first walk,
//     so a mesh with a few flipped faces becomes one consistently wound patch.
//  2. Facing: each patch faces out when a ray from its front side reaches
//     infinity through an even number of surfaces (the parity rule the exact
//     solid path uses).  A few rays per patch, from its largest triangles
//     along both normals, vote by area; a globally inverted mesh and an inner
//     shell of either winding (a hollow ball) are both decided this way.
// Duplicate faces (the same three welded corners, either winding) are dropped:
// two copies of a wall would count it twice, and two opposite copies would
// cancel it.
#pragma once

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/winding_number.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace vdbvox {

struct OrientationRepair {
    uint64_t degenerateTriangles = 0; ///< dropped: two corners at one position
    uint64_t duplicateTriangles = 0;  ///< dropped: the same corners as an earlier triangle
    uint64_t patches = 0;             ///< consistently wound patches after step 1
    uint64_t reorientedTriangles = 0; ///< flipped by step 1 to agree with their patch
    uint64_t flippedPatches = 0;      ///< patches turned round by step 2
    uint64_t flippedTriangles = 0;    ///< triangles in them
    /// "2 duplicate faces dropped, 14 triangles re-wound to match their patch, 1 of 3 patches turned to face out" or "".
    std::string summary() const;
};

/// A welded soup: unique positions and triangles into them.
struct OrientedSoup {
    std::vector<DVec3> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> source; ///< per triangle: its index in the mesh it came from
    /// Edges not used exactly once in each direction by `triangles`:
    /// boundaries, non-manifold edges and windings the repair could not
    /// reconcile (vertex pairs, lower index first, in ascending order).
    std::vector<std::array<uint32_t, 2>> featureEdges;
    /// The winding-number hierarchy over `triangles` as returned, in the
    /// mesh's coordinates.  Step 2 needs one for its rays; when neither step
    /// changed a triangle it is this soup's, and otherwise it is rebuilt, so
    /// the solid never builds a second one.
    std::optional<WindingNumber> hierarchy;
};

/// The mesh's triangles welded by exact position, without degenerate and
/// duplicate faces, each patch wound to face out (see the file comment).
OrientedSoup orientOutward(const Mesh& mesh, OrientationRepair* report = nullptr, int threads = 0);

} // namespace vdbvox
