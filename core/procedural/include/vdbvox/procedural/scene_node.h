// procedural/scene_node.h — procedural scenes: catalogue shapes combined by CSG
// (union, intersection, difference), each coloured by a constant or by a
// palette over position, height or density.
//
// Runs on: host.  A built scene is immutable and safe to evaluate from many
// threads (generateInto() does).
//
// Semantics (docs/FORMATS.md, "Scene files"): a scene is a list of layers
// folded left to right — each layer combines with everything before it by its
// `op` (union by default).  Where layers overlap in a union, the later layer's
// colour wins (it paints over), as in a paint program.  A difference keeps the
// colour of what it cuts; an intersection the colour of the layers before it.
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/base/voxel.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/shapes.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

/// A node of a CSG scene: a signed distance plus a colour where it is inside.
class SceneNode {
public:
    virtual ~SceneNode() = default;
    /// World-unit signed distance (or a function with the same sign); <= 0 inside.
    virtual double signedDistance(const DVec3& p) const = 0;
    /// The colour of the voxel whose centre is p; only asked where signedDistance(p) <= 0.
    virtual Rgba8 colourAt(const DVec3& p) const = 0;
    /// A world box containing every point with signedDistance <= 0.
    virtual void worldBounds(DVec3& lo, DVec3& hi) const = 0;
    /// Whether signedDistance is a distance bound (Shape::boundsDistance):
    /// a leaf's shape's; the CSG ops (min, max, max with the negation) and
    /// translations keep it.
    virtual bool boundsDistance() const = 0;
};

enum class CsgOp { Union, Intersection, Difference };
CsgOp parseCsgOp(const std::string& text); ///< "union|intersection|difference" (also add, intersect, subtract)

/// A catalogue shape with its colouring.
std::unique_ptr<SceneNode> makeLeaf(std::unique_ptr<Shape> shape, Colouring colouring);
/// (((first op1 second) op2 third) ...): `ops[i]` combines layer i with the layers before it; ops[0] is ignored.
std::unique_ptr<SceneNode> makeLayers(std::vector<std::unique_ptr<SceneNode>> layers, std::vector<CsgOp> ops);
/// `child` moved by `offset` (world units).
std::unique_ptr<SceneNode> makeTranslated(std::shared_ptr<const SceneNode> child, const DVec3& offset);

} // namespace vdbvox
