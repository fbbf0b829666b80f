// mesh/mesh.h — the triangle mesh (the thesis's Mesh class).
//
// Runs on: host.  Immutable after loading; safe to read from many threads.
// Files in and out: mesh_io.h.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/voxel.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// A diffuse texture (map_Kd): 8-bit texels, sampled bilinearly with
/// wrap-around; (0,0) is the image's bottom-left corner, as in OBJ.
struct Texture {
    int width = 0;
    int height = 0;
    std::vector<Rgba8> texels; ///< row-major, top row first (as stored in image files)
    Rgba8 sample(double u, double v) const;
};

struct Material {
    std::string name;
    Rgba8 diffuse = Rgba8(200, 200, 200, 255); ///< Kd (and d for alpha)
    std::string diffuseTexture;                ///< map_Kd path as written in the .mtl
    std::shared_ptr<const Texture>
        texture; ///< the loaded map_Kd; null when absent or unreadable (a warning says which)
};

struct Mesh {
    std::vector<DVec3> positions;
    std::vector<Vec3> normals;        ///< per vertex; may be empty
    std::vector<glm::vec2> texcoords; ///< OBJ vt entries; may be empty
    /// Per triangle, parallel to `triangles`: indices into texcoords, or
    /// kNoTexcoord; empty when no face has texture coordinates.
    std::vector<std::array<uint32_t, 3>> triangleTexcoords;
    std::vector<Rgba8> vertexColours; ///< per vertex; may be empty
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<int32_t> triangleMaterial; ///< per triangle index into materials, -1 = none; may be empty
    std::vector<Material> materials;
    uint64_t skippedTriangles = 0;     ///< degenerate (repeated index) faces dropped while reading
    std::vector<std::string> warnings; ///< e.g. a missing .mtl file

    /// World bounds of the vertices used by triangles (of every point for a cloud).
    void bounds(DVec3& lo, DVec3& hi) const;
    /// Vertices and no triangles: a point cloud (normals and colours per point, when present).
    bool isPointCloud() const { return triangles.empty() && !positions.empty(); }
};

constexpr uint32_t kNoTexcoord = 0xffffffffu;

/// Colour given to voxels of meshes without materials or vertex colours.
constexpr Rgba8 kDefaultMeshColour = Rgba8(200, 200, 200, 255);

} // namespace vdbvox
