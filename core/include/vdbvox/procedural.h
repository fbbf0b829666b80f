// procedural.h — procedural "signal" fields (the thesis's generation functions)
// and their voxelization into any backend.
//
// Runs on: host.  Shapes are immutable after construction and safe to evaluate
// from many threads; generateInto() parallelises over x-slabs with TBB and
// inserts the slabs in order, so the result does not depend on thread count.
//
// A shape is a signed distance in world units (negative inside).  A voxel is
// set when the shape's distance at the voxel's centre is <= 0.
#pragma once

#include "vdbvox/math.h"
#include "vdbvox/voxel.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

class Volume;

/// One documented parameter of a shape.
struct ShapeParameter {
    std::string name;
    std::vector<double> defaults; ///< 1 value for scalars, 3 for vectors
    std::string help;
};

class Shape {
public:
    virtual ~Shape() = default;
    virtual std::string name() const = 0;
    /// Signed distance (world units) from p to the surface; negative inside.
    virtual double signedDistance(const DVec3& p) const = 0;
    /// A world box containing every point where signedDistance <= 0.
    virtual void worldBounds(DVec3& lo, DVec3& hi) const = 0;
};

/// Parameter values by name; vectors are 3 values.
using ShapeParams = std::map<std::string, std::vector<double>>;

/// Shape names generate accepts, each with its parameters and defaults.
struct ShapeInfo {
    std::string name;
    std::string help;
    std::vector<ShapeParameter> parameters;
};
const std::vector<ShapeInfo>& shapeCatalogue();

/// Builds a shape; unknown names or parameters throw UsageError listing the valid ones.
std::unique_ptr<Shape> makeShape(const std::string& name, const ShapeParams& params);

/// Parses "radius=0.5,center=0;0;0" (vector components separated by ';').
ShapeParams parseShapeParams(const std::string& text);

struct GenerateStats {
    uint64_t voxelsSet = 0;
    uint64_t voxelsEvaluated = 0;
    double milliseconds = 0.0;
};

/// Sets every voxel of `volume.extent()` whose centre is inside `shape` to
/// `colour` (alpha 0 erases them: CSG difference).  Only voxels inside the
/// shape's world bounds are evaluated.
GenerateStats generateInto(Volume& volume, const Shape& shape, Rgba8 colour, int threads = 0);

/// Upper estimate of the voxels `shape` sets in a grid with `xform` (its bounding box).
uint64_t estimateShapeVoxels(const Shape& shape, const class Transform& xform, int res);

} // namespace vdbvox
