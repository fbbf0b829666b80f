// mesh/winding_number.h — the generalized winding number of a triangle soup
// or an oriented point cloud, evaluated fast through a bounding volume
// hierarchy.
//
// Runs on: host.  Immutable after construction; every query is const and
// safe from many threads.
//
// The winding number w(q) is the signed solid angle the surface subtends at
// q over 4 pi (Jacobson, Kavan and Sorkine-Hornung 2013): 1 inside a closed
// outward-oriented mesh, 0 outside, and a smooth field in between that spans
// holes, so "inside" = w >= 0.5 is meaningful for open, cracked and
// non-manifold surfaces too.  Summing every triangle is O(F) per query;
// here a BVH groups the elements, and a node far from q (its centre farther
// than beta times its radius) contributes through a second-order Taylor
// expansion of the dipole field around its area-weighted centre — Barill et
// al. 2018's scheme ("Fast winding numbers for soups and clouds"), also for
// point clouds where each point carries a normal and an area.  Near nodes
// are opened down to leaves, which sum exact solid angles (triangles) or
// point dipoles (clouds).  Each query also returns a strict bound on what the
// expansions left out (the Taylor remainder, from |D^4 (1/r)| <= 24 / r^5),
// so a caller can tell a decided value from one that needs a closer look.
#pragma once

#include "vdbvox/base/math.h"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace vdbvox {

/// A winding number value and how far the far-field expansions may be off.
struct WindingValue {
    double w = 0.0;
    double bound = 0.0; ///< |w - exact| <= bound (exact arithmetic; floats add ~1e-12)
};

class WindingNumber {
public:
    /// Over triangles `triangles` of `positions`, as oriented (winding b-a x c-a
    /// points out).  Triangles with repeated indices contribute nothing.
    static WindingNumber fromTriangles(const std::vector<DVec3>& positions,
                                       const std::vector<std::array<uint32_t, 3>>& triangles);
    /// Over points with unit outward normals and the surface area each stands for.
    static WindingNumber fromPoints(const std::vector<DVec3>& positions, const std::vector<DVec3>& normals,
                                    const std::vector<double>& areas);

    WindingNumber(WindingNumber&&) noexcept;
    WindingNumber& operator=(WindingNumber&&) noexcept;
    ~WindingNumber();

    /// The hierarchical evaluation: nodes whose centre is farther than
    /// `beta` radii from q use their expansion.  beta = 2 is Barill et al.'s
    /// choice; larger is slower and closer (measured errors: docs/ARCHITECTURE.md).
    WindingValue evaluate(const DVec3& q, double beta = 2.0) const;
    /// The direct sum over every element, O(F): the reference for tests.
    double exact(const DVec3& q) const;
    /// How many times a ray from `origin` along `dir` crosses the triangles
    /// (0 for point clouds), excluding hits closer than `minT`.
    uint32_t rayCrossings(const DVec3& origin, const DVec3& dir, double minT) const;

    size_t elementCount() const;
    size_t nodeCount() const;
    /// Heap bytes of the hierarchy, for memory estimates.
    size_t memoryBytes() const;
    /// What fromTriangles / fromPoints will allocate for `elements`.
    static size_t estimateBytes(size_t elements);

private:
    struct Impl;
    explicit WindingNumber(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

} // namespace vdbvox
