// mesh/closed_mesh.h — whether a mesh bounds a volume: its edges' uses.
//
// Runs on: host.  A pure function of the mesh.  A mesh is closed when every
// edge is used by exactly two triangles that run along it in opposite
// directions (after welding vertices by exact position).  The solid
// voxelizer refuses meshes that are not, and `info` reports it.
#pragma once

#include "vdbvox/mesh/mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox {

/// Where a mesh fails to bound a volume (empty when it is closed).
struct ClosedMeshCheck {
    uint64_t boundaryEdges = 0;    ///< edges used by one triangle
    uint64_t nonManifoldEdges = 0; ///< edges used by more than two
    /// Edges whose two triangles run along them in the same direction: the
    /// neighbours' windings disagree, so "inside" is not defined consistently.
    uint64_t inconsistentEdges = 0;
    /// A few of the offending edges (their end points), the first in
    /// position order, so a message can say where the holes are.
    std::vector<std::array<DVec3, 2>> examples;
    /// "223 boundary edges, 4 non-manifold edges, 2 inconsistently oriented edges" or "".
    std::string problem() const;
    /// problem() and where: "... (e.g. edges (0,0,0)-(1,0,0), (1,0,0)-(1,1,0))".
    std::string problemWithExamples() const;
};
/// Counts edge uses by vertex position (so unwelded duplicates do not count as holes).
ClosedMeshCheck checkClosedMesh(const Mesh& mesh);

/// Vertices welded by exact position (-0 and +0 alike): the id of each of
/// `positions`, ids numbered in order of first appearance; the unique
/// positions, indexed by id, go to `unique` when given.
std::vector<uint32_t> weldByPosition(const std::vector<DVec3>& positions, std::vector<DVec3>* unique = nullptr);

} // namespace vdbvox
