// procedural/shapes.h — the catalogue of procedural "signal" fields (the
// thesis's generation functions): sphere, box, torus, cylinder, gyroid,
// height field, noise, scatter, Menger sponge.
//
// Runs on: host.  Shapes are immutable after construction and safe to
// evaluate from many threads.  A shape is a signed distance in world units
// (negative inside), nothing else: colour belongs to scenes (scene_node.h),
// voxelization to generate.h.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/voxel.h"

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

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
    /// Whether signedDistance is a distance bound: it changes by no more
    /// than the distance moved (1-Lipschitz), so no surface lies within
    /// signedDistance(p) of a point p outside.  The exact distances are;
    /// the implicit domain shapes and the Menger sponge (sign only) are not.
    virtual bool boundsDistance() const { return false; }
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

} // namespace vdbvox
