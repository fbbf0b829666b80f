// scene.h — procedural scenes: catalogue shapes combined by CSG (union,
// intersection, difference), each coloured by a constant or by a palette over
// position, height or density; read from JSON scene files or `--shape` specs.
//
// Runs on: host.  A built scene is immutable and safe to evaluate from many
// threads (generateInto() does).  Parsing is single-threaded.
//
// Semantics (docs/FORMATS.md, "Scene files"): a scene is a list of layers
// folded left to right — each layer combines with everything before it by its
// `op` (union by default).  Where layers overlap in a union, the later layer's
// colour wins (it paints over), as in a paint program.  A difference keeps the
// colour of what it cuts; an intersection the colour of the layers before it.
#pragma once

#include "vdbvox/coord.h"
#include "vdbvox/math.h"
#include "vdbvox/procedural.h"
#include "vdbvox/voxel.h"

#include <memory>
#include <string>
#include <vector>

namespace vdbvox {

class Transform;
class Volume;

/// A colour ramp: evenly spaced stops, linearly interpolated in 8-bit sRGB.
class Palette {
public:
    Palette() = default;
    explicit Palette(std::vector<Rgba8> stops);
    /// Named ramps: grey, heat, terrain, rainbow, ocean.  Unknown names throw
    /// UsageError listing the valid ones.
    static Palette named(const std::string& name);
    static const std::vector<std::string>& names();
    /// t in [0,1] (clamped).
    Rgba8 at(double t) const;
    bool empty() const { return mStops.empty(); }

private:
    std::vector<Rgba8> mStops;
};

/// What a palette is indexed by.
enum class ColourBy { Constant, X, Y, Z, Radius, Density };

/// How a layer's voxels are coloured.  `lo`/`hi` map the indexing quantity
/// to the palette's [0,1]: world coordinates for x/y/z (default -1..1), the
/// distance from the world origin for radius (0..1.75), and for density the
/// depth inside the shape in world units (0..0.25).
struct Colouring {
    ColourBy by = ColourBy::Constant;
    Rgba8 colour{230, 140, 60, 255};
    Palette palette;
    double lo = -1.0;
    double hi = 1.0;

    Rgba8 evaluate(const DVec3& p, double signedDistance) const;
    /// Parses "x|y|z|height|radius|density" (height = y) and sets the default range.
    static ColourBy parseBy(const std::string& text);
    static void defaultRange(ColourBy by, double& lo, double& hi);
};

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
};

enum class CsgOp { Union, Intersection, Difference };
CsgOp parseCsgOp(const std::string& text); ///< "union|intersection|difference" (also add, intersect, subtract)

/// A catalogue shape with its colouring.
std::unique_ptr<SceneNode> makeLeaf(std::unique_ptr<Shape> shape, Colouring colouring);
/// (((first op1 second) op2 third) ...): `ops[i]` combines layer i with the layers before it; ops[0] is ignored.
std::unique_ptr<SceneNode> makeLayers(std::vector<std::unique_ptr<SceneNode>> layers, std::vector<CsgOp> ops);
/// `child` moved by `offset` (world units).
std::unique_ptr<SceneNode> makeTranslated(std::shared_ptr<const SceneNode> child, const DVec3& offset);

/// A parsed scene and the settings its file may carry.
struct Scene {
    std::shared_ptr<const SceneNode> root;
    int resolution = 0; ///< 0 = not given by the file
};

/// Reads a JSON scene file.  Syntax and meaning errors throw vdbvox::Error
/// naming the file, line and column ("scene.json:4:17: ...").
Scene loadSceneFile(const std::string& path, const Colouring& defaultColouring);
/// The same from text; `name` is used in messages (the fuzz target's entry point).
Scene parseSceneText(const std::string& text, const std::string& name, const Colouring& defaultColouring);

/// Builds a scene from `--shape` specs "name:key=value,...", folded in order.
/// Besides the shape's parameters a spec takes op=union|intersection|difference,
/// color=r;g;b[;a], palette=NAME, by=x|y|z|height|radius|density, range=lo;hi.
/// Errors throw UsageError naming the spec.
std::shared_ptr<const SceneNode> parseShapeSpecs(const std::vector<std::string>& specs,
                                                 const Colouring& defaultColouring);

/// Sets every voxel of `volume.extent()` whose centre is inside `scene` to the
/// scene's colour there; with `erase`, clears them instead.  Parallel over
/// x-slabs, inserted in order (the result does not depend on `threads`); only
/// the scene's world bounds are evaluated and no dense intermediate is built.
GenerateStats generateInto(Volume& volume, const SceneNode& scene, int threads = 0, bool erase = false);
uint64_t estimateSceneVoxels(const SceneNode& scene, const Transform& xform, const CoordBBox& extent);

} // namespace vdbvox
