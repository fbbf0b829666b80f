// accel_fixtures.h — volumes and accelerated views shared by the render/accel
// tests (test-only, host).
#pragma once

#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/render/accel/octree_acceleration.h"
#include "vdbvox/render/accel/start_depth.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/volume/registry.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace vdbvox::test {

/// An empty res^3 volume of `backend` over the world cube [-1, 1]^3.
inline std::unique_ptr<Volume> makeVolume(const std::string& backend, int res)
{
    return BackendRegistry::global().require(backend).create(CoordBBox::fromDim(res, res, res),
                                                             Transform(2.0 / res, DVec3(-1.0)));
}

/// An octree view with the bricks and cube table the CPU renderer builds for
/// it per frame (owned here; the view points into them, so no copies).
struct AcceleratedOctree {
    OctreeCubeTable table;
    OctreeBricks bricks;
    OctreeView view;
    explicit AcceleratedOctree(const OctreeView& plain)
        : table(OctreeCubeTable::build(plain)), bricks(OctreeBricks::build(plain)), view(plain)
    {
        view.cubes = table.view();
        view.bricks = bricks.view();
    }
    AcceleratedOctree(const AcceleratedOctree&) = delete;
    AcceleratedOctree& operator=(const AcceleratedOctree&) = delete;
};

/// A volume that exercises every kind of cube a brick grid holds: scattered
/// voxels (bricks), a solid block (uniform cells of 8^3 and larger), a
/// translucent shell, and empty space of every size between them.
inline std::unique_ptr<Volume> mixedOctree(int res)
{
    auto v = makeVolume("octree", res);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> pos(0, res - 1);
    for (int i = 0; i < 400; ++i) v->setVoxel(Coord(pos(rng), pos(rng), pos(rng)), Rgba8(uint8_t(i), 9, 200, 255));
    generateInto(*v, *makeShape("box", parseShapeParams("center=-0.35;-0.3;-0.4,half_size=0.4;0.35;0.3")),
                 Rgba8(1, 2, 3, 255));
    generateInto(*v, *makeShape("sphere", parseShapeParams("center=0.45;0.4;0.4,radius=0.3")), Rgba8(40, 50, 60, 128));
    return v;
}

/// Checks a start-depth refinement cube by cube over a cube table of 8^3
/// cubes at `origin`, `dims` cubes per axis (the grid the refinement answers
/// for) against the volume's voxels: Voxels where the bits are exactly the
/// set voxels (word z, bit x + 8y), Empty only where none is set, WholeCube
/// only where all are.  Returns the cubes answered with their voxels.
inline size_t expectRefinementIsTheVoxels(const CubeRefinement& refinement, const int32_t origin[3],
                                          const int32_t dims[3], const Volume& v)
{
    size_t answered = 0;
    for (int32_t z = 0; z < dims[2]; ++z)
        for (int32_t y = 0; y < dims[1]; ++y)
            for (int32_t x = 0; x < dims[0]; ++x) {
                const int64_t index = (int64_t(z) * dims[1] + y) * dims[0] + x;
                const Coord corner(origin[0] + 8 * x, origin[1] + 8 * y, origin[2] + 8 * z);
                uint64_t words[8] = {};
                const CubeRefinement::Answer answer = refinement.refine(index, words);
                for (int i = 0; i < 512; ++i) {
                    const int dx = i & 7, dy = (i >> 3) & 7, dz = i >> 6;
                    const bool set = !v.getVoxel(Coord(corner.x + dx, corner.y + dy, corner.z + dz)).isEmpty();
                    const bool said = answer == CubeRefinement::Answer::Voxels
                                          ? ((words[dz] >> (dx + 8 * dy)) & 1u) != 0
                                          : answer == CubeRefinement::Answer::WholeCube;
                    if (set != said) {
                        ADD_FAILURE() << "cube " << corner.x << "," << corner.y << "," << corner.z << " voxel " << dx
                                      << "," << dy << "," << dz << ": set " << set << ", answer " << int(answer);
                        return answered;
                    }
                }
                answered += answer == CubeRefinement::Answer::Voxels;
            }
    return answered;
}

/// Rays from all around and inside, including the ones that make ties: from
/// integer points along diagonals and axes (through cube edges and corners).
inline std::vector<Ray> testRays(int res, int count)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.5f * res, 1.5f * res), dir(-1.0f, 1.0f);
    std::uniform_int_distribution<int> cell(-8, res + 8), pick(0, 12);
    std::vector<Ray> rays;
    const Vec3 exact[] = {{1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {1, 0, 0}, {0, 0, -1}, {-1, 1, 1}, {1, -2, 0}, {2, 1, -1}};
    for (int i = 0; i < count; ++i) {
        Ray r;
        if (i % 3 == 0) {
            r.origin = Vec3(float(cell(rng)), float(cell(rng)), float(cell(rng)));
            r.dir = glm::normalize(exact[pick(rng) % 8]);
        } else {
            r.origin = Vec3(u(rng), u(rng), u(rng));
            Vec3 d(dir(rng), dir(rng), dir(rng));
            // Half of them aimed at a point inside, so that most meet something.
            if (i % 3 == 1) d = Vec3(float(cell(rng)), float(cell(rng)), float(cell(rng))) - r.origin;
            if (i % 5 == 0) d[pick(rng) % 3] = 0.0f;
            if (glm::length(d) < 1e-3f) d = Vec3(0.3f, -0.2f, 0.9f);
            r.dir = glm::normalize(d);
        }
        r.tmin = i % 4 == 0 ? 0.0f : 0.25f * float(pick(rng));
        rays.push_back(r);
    }
    return rays;
}

} // namespace vdbvox::test
