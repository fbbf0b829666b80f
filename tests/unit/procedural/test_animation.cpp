// test_animation.cpp — frame edits change exactly the voxels they should, on
// every backend, through the backend's own edit operations.
#include "test_util.h"

#include "vdbvox/procedural/animation.h"
#include "vdbvox/base/error.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/procedural/generate.h"

#include <functional>
#include <map>

using namespace vdbvox;

namespace {

constexpr int kRes = 32; // a power of two: the octree rounds its cube up to one
const Rgba8 kBase(200, 100, 50, 255);
const Rgba8 kTool(10, 20, 250, 255);

Colouring constant(Rgba8 c)
{
    Colouring k;
    k.colour = c;
    return k;
}

/// The expected voxels, by brute force over voxel centres.
std::map<Coord, Rgba8> expected(const std::function<Rgba8(const DVec3&)>& valueAt)
{
    const Transform xform(2.0 / kRes, DVec3(-1.0));
    std::map<Coord, Rgba8> out;
    for (int x = 0; x < kRes; ++x)
        for (int y = 0; y < kRes; ++y)
            for (int z = 0; z < kRes; ++z) {
                const Rgba8 v = valueAt(xform.voxelCenter(Coord(x, y, z)));
                if (!v.isEmpty()) out[Coord(x, y, z)] = v;
            }
    return out;
}

/// Voxels that differ, with the first few described (readable failures).
std::string describeDifference(const std::map<Coord, Rgba8>& got, const std::map<Coord, Rgba8>& want)
{
    std::string out;
    size_t n = 0;
    auto note = [&](const Coord& c, Rgba8 g, Rgba8 w) {
        if (++n <= 5)
            out += detail::concat(" (", c.x, ",", c.y, ",", c.z, "): got ", g.packed(), " want ", w.packed(), ";");
    };
    for (const auto& [c, w] : want) {
        auto it = got.find(c);
        const Rgba8 g = it == got.end() ? Rgba8() : it->second;
        if (g != w) note(c, g, w);
    }
    for (const auto& [c, g] : got)
        if (!want.count(c)) note(c, g, Rgba8());
    return n == 0 ? std::string() : detail::concat(n, " voxels differ:", out);
}

std::map<Coord, Rgba8> contents(const Volume& v)
{
    std::map<Coord, Rgba8> out;
    v.forEachActive([&](const Coord& c, Rgba8 value) { out[c] = value; });
    return out;
}

class AnimationEdits : public ::testing::TestWithParam<std::string> {
protected:
    std::unique_ptr<Volume> baseSphere() const
    {
        auto v = BackendRegistry::global()
                     .require(GetParam())
                     .create(CoordBBox::fromDim(kRes, kRes, kRes), Transform(2.0 / kRes, DVec3(-1.0)));
        generateInto(*v, *parseShapeSpecs({"sphere:radius=0.7"}, constant(kBase)));
        return v;
    }
    static AnimationEdit edit(EditKind kind)
    {
        AnimationEdit e;
        e.kind = kind;
        e.tool = parseShapeSpecs({"sphere:radius=0.2"}, constant(kTool));
        e.from = DVec3(-0.9, 0.1, 0.0);
        e.to = DVec3(0.9, 0.1, 0.0);
        return e;
    }
    static bool inBase(const DVec3& p) { return glm::length(p) <= 0.7; }
    static bool inToolAt(const AnimationEdit& e, int frame, int frames, const DVec3& p)
    {
        return glm::length(p - e.offsetAt(frame, frames)) <= 0.2;
    }
};

} // namespace

TEST_P(AnimationEdits, CarveErasesExactlyTheTunnel)
{
    const int frames = 5;
    auto v = baseSphere();
    const AnimationEdit e = edit(EditKind::Carve);
    for (int f = 0; f < frames; ++f) {
        const uint64_t before = v->activeVoxelCount();
        const EditStats s = applyAnimationEdit(*v, e, f, frames);
        EXPECT_GT(s.voxelsWritten, 0u);
        EXPECT_LE(v->activeVoxelCount(), before) << "carving only removes";
        const auto truth = expected([&](const DVec3& p) {
            bool carved = false;
            for (int g = 0; g <= f; ++g) carved = carved || inToolAt(e, g, frames, p);
            return inBase(p) && !carved ? kBase : Rgba8();
        });
        ASSERT_EQ(describeDifference(contents(*v), truth), "") << "frame " << f;
    }
    EXPECT_DOUBLE_EQ(e.offsetAt(frames - 1, frames).x, 0.9) << "the last frame reaches the path's end";
}

TEST_P(AnimationEdits, MoveLeavesTheToolOnlyAtItsLastPosition)
{
    const int frames = 4;
    auto v = baseSphere();
    const AnimationEdit e = edit(EditKind::Move);
    for (int f = 0; f < frames; ++f) applyAnimationEdit(*v, e, f, frames);
    const auto truth = expected([&](const DVec3& p) {
        if (inToolAt(e, frames - 1, frames, p)) return kTool;
        bool passed = false;
        for (int g = 0; g < frames - 1; ++g) passed = passed || inToolAt(e, g, frames, p);
        return inBase(p) && !passed ? kBase : Rgba8();
    });
    EXPECT_EQ(describeDifference(contents(*v), truth), "");
}

TEST_P(AnimationEdits, GrowAddsATrailOverTheBase)
{
    const int frames = 3;
    auto v = baseSphere();
    const AnimationEdit e = edit(EditKind::Grow);
    for (int f = 0; f < frames; ++f) applyAnimationEdit(*v, e, f, frames);
    const auto truth = expected([&](const DVec3& p) {
        for (int g = 0; g < frames; ++g)
            if (inToolAt(e, g, frames, p)) return kTool;
        return inBase(p) ? kBase : Rgba8();
    });
    EXPECT_EQ(describeDifference(contents(*v), truth), "");
}

INSTANTIATE_TEST_SUITE_P(AllBackends, AnimationEdits, ::testing::Values("dense", "octree", "vdb"));

TEST(Animation, EditNamesAreValidated)
{
    EXPECT_EQ(parseEditKind("carve"), EditKind::Carve);
    EXPECT_EQ(parseEditKind("none"), EditKind::None);
    EXPECT_THROW(parseEditKind("explode"), UsageError);
}
