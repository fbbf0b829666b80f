// scene_node.cpp — CSG layers, leaves and translation (host).
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/base/error.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vdbvox {

namespace {

class ShapeLeaf final : public SceneNode {
public:
    ShapeLeaf(std::shared_ptr<const Shape> shape, Colouring c) : mShape(std::move(shape)), mColouring(std::move(c)) {}
    double signedDistance(const DVec3& p) const override { return mShape->signedDistance(p); }
    Rgba8 colourAt(const DVec3& p) const override { return mColouring.evaluate(p, mShape->signedDistance(p)); }
    void worldBounds(DVec3& lo, DVec3& hi) const override { mShape->worldBounds(lo, hi); }
    bool boundsDistance() const override { return mShape->boundsDistance(); }

private:
    std::shared_ptr<const Shape> mShape;
    Colouring mColouring;
};

class Layers final : public SceneNode {
public:
    Layers(std::vector<std::unique_ptr<SceneNode>> layers, std::vector<CsgOp> ops)
        : mLayers(std::move(layers)), mOps(std::move(ops))
    {}
    double signedDistance(const DVec3& p) const override
    {
        double d = mLayers[0]->signedDistance(p);
        for (size_t i = 1; i < mLayers.size(); ++i) {
            const double e = mLayers[i]->signedDistance(p);
            switch (mOps[i]) {
            case CsgOp::Union: d = std::min(d, e); break;
            case CsgOp::Intersection: d = std::max(d, e); break;
            case CsgOp::Difference: d = std::max(d, -e); break;
            }
        }
        return d;
    }
    bool boundsDistance() const override
    {
        for (const auto& layer : mLayers)
            if (!layer->boundsDistance()) return false;
        return true;
    }
    Rgba8 colourAt(const DVec3& p) const override
    {
        // The last union layer that contains p painted it; differences and
        // intersections only remove, so they never paint.
        for (size_t i = mLayers.size(); i-- > 1;)
            if (mOps[i] == CsgOp::Union && mLayers[i]->signedDistance(p) <= 0.0) return mLayers[i]->colourAt(p);
        return mLayers[0]->colourAt(p);
    }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        mLayers[0]->worldBounds(lo, hi);
        for (size_t i = 1; i < mLayers.size(); ++i) {
            DVec3 l, h;
            mLayers[i]->worldBounds(l, h);
            if (mOps[i] == CsgOp::Union) {
                lo = glm::min(lo, l);
                hi = glm::max(hi, h);
            } else if (mOps[i] == CsgOp::Intersection) {
                lo = glm::max(lo, l);
                hi = glm::min(hi, h); // may become empty: candidateBox() handles it
            }
        }
    }

private:
    std::vector<std::unique_ptr<SceneNode>> mLayers;
    std::vector<CsgOp> mOps;
};

class Translated final : public SceneNode {
public:
    Translated(std::shared_ptr<const SceneNode> child, const DVec3& offset) : mChild(std::move(child)), mOffset(offset)
    {}
    double signedDistance(const DVec3& p) const override { return mChild->signedDistance(p - mOffset); }
    Rgba8 colourAt(const DVec3& p) const override { return mChild->colourAt(p - mOffset); }
    bool boundsDistance() const override { return mChild->boundsDistance(); }
    void worldBounds(DVec3& lo, DVec3& hi) const override
    {
        mChild->worldBounds(lo, hi);
        lo += mOffset;
        hi += mOffset;
    }

private:
    std::shared_ptr<const SceneNode> mChild;
    DVec3 mOffset;
};

} // namespace

CsgOp parseCsgOp(const std::string& text)
{
    if (text == "union" || text == "add") return CsgOp::Union;
    if (text == "intersection" || text == "intersect") return CsgOp::Intersection;
    if (text == "difference" || text == "subtract") return CsgOp::Difference;
    throw UsageError("unknown CSG op '" + text + "' (known: union, intersection, difference)");
}

std::unique_ptr<SceneNode> makeLeaf(std::unique_ptr<Shape> shape, Colouring colouring)
{
    return std::make_unique<ShapeLeaf>(std::shared_ptr<const Shape>(std::move(shape)), std::move(colouring));
}

std::unique_ptr<SceneNode> makeLayers(std::vector<std::unique_ptr<SceneNode>> layers, std::vector<CsgOp> ops)
{
    VDBVOX_CHECK(!layers.empty(), "a scene needs at least one shape");
    VDBVOX_CHECK(ops.size() == layers.size(), "makeLayers: one op per layer");
    if (layers.size() == 1) return std::move(layers.front());
    return std::make_unique<Layers>(std::move(layers), std::move(ops));
}

std::unique_ptr<SceneNode> makeTranslated(std::shared_ptr<const SceneNode> child, const DVec3& offset)
{
    return std::make_unique<Translated>(std::move(child), offset);
}

} // namespace vdbvox
