// scene.cpp — CSG scene nodes, palettes, the scene-file and --shape parsers,
// and the parallel generation of a scene into a backend (host).
#include "vdbvox/scene.h"
#include "vdbvox/error.h"
#include "vdbvox/progress.h"
#include "vdbvox/system.h"
#include "vdbvox/transform.h"
#include "vdbvox/volume.h"

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace vdbvox {

// ---------------------------------------------------------------- palettes

Palette::Palette(std::vector<Rgba8> stops) : mStops(std::move(stops)) {}

const std::vector<std::string>& Palette::names()
{
    static const std::vector<std::string> n = {"grey", "heat", "terrain", "rainbow", "ocean"};
    return n;
}

Palette Palette::named(const std::string& name)
{
    // Hand-picked stops (ours); each ramp rises in brightness so height or
    // density reads at a glance.
    if (name == "grey" || name == "gray") return Palette({{24, 24, 24, 255}, {240, 240, 240, 255}});
    if (name == "heat")
        return Palette(
            {{20, 0, 0, 255}, {170, 20, 0, 255}, {240, 120, 0, 255}, {255, 220, 60, 255}, {255, 255, 230, 255}});
    if (name == "terrain")
        return Palette(
            {{30, 60, 150, 255}, {220, 200, 140, 255}, {70, 150, 60, 255}, {120, 90, 60, 255}, {245, 245, 250, 255}});
    if (name == "rainbow")
        return Palette(
            {{120, 40, 200, 255}, {40, 90, 230, 255}, {40, 200, 120, 255}, {240, 220, 40, 255}, {230, 50, 40, 255}});
    if (name == "ocean") return Palette({{5, 20, 60, 255}, {20, 100, 170, 255}, {120, 220, 230, 255}});
    std::string list;
    for (const auto& n : names()) list += (list.empty() ? "" : ", ") + n;
    throw UsageError("unknown palette '" + name + "' (known: " + list + ")");
}

Rgba8 Palette::at(double t) const
{
    if (mStops.empty()) return Rgba8(255, 255, 255, 255);
    if (mStops.size() == 1 || !(t > 0.0)) return mStops.front();
    if (t >= 1.0) return mStops.back();
    const double s = t * double(mStops.size() - 1);
    const size_t i = std::min(size_t(s), mStops.size() - 2);
    const double f = s - double(i);
    const Rgba8 a = mStops[i], b = mStops[i + 1];
    auto mix = [f](uint8_t x, uint8_t y) { return uint8_t(std::lround(double(x) + (double(y) - double(x)) * f)); };
    return Rgba8(mix(a.r(), b.r()), mix(a.g(), b.g()), mix(a.b(), b.b()), mix(a.a(), b.a()));
}

ColourBy Colouring::parseBy(const std::string& text)
{
    if (text == "x") return ColourBy::X;
    if (text == "y" || text == "height") return ColourBy::Y;
    if (text == "z") return ColourBy::Z;
    if (text == "radius") return ColourBy::Radius;
    if (text == "density") return ColourBy::Density;
    throw UsageError("unknown palette index '" + text + "' (known: x, y, z, height, radius, density)");
}

void Colouring::defaultRange(ColourBy by, double& lo, double& hi)
{
    switch (by) {
    case ColourBy::Radius: lo = 0.0, hi = 1.75; break;
    case ColourBy::Density: lo = 0.0, hi = 0.25; break;
    default: lo = -1.0, hi = 1.0; break;
    }
}

Rgba8 Colouring::evaluate(const DVec3& p, double signedDistance) const
{
    double v = 0.0;
    switch (by) {
    case ColourBy::Constant: return colour;
    case ColourBy::X: v = p.x; break;
    case ColourBy::Y: v = p.y; break;
    case ColourBy::Z: v = p.z; break;
    case ColourBy::Radius: v = glm::length(p); break;
    case ColourBy::Density: v = -signedDistance; break;
    }
    return palette.at(hi > lo ? (v - lo) / (hi - lo) : 0.0);
}

// ---------------------------------------------------------------- nodes

namespace {

class ShapeLeaf final : public SceneNode {
public:
    ShapeLeaf(std::shared_ptr<const Shape> shape, Colouring c) : mShape(std::move(shape)), mColouring(std::move(c)) {}
    double signedDistance(const DVec3& p) const override { return mShape->signedDistance(p); }
    Rgba8 colourAt(const DVec3& p) const override { return mColouring.evaluate(p, mShape->signedDistance(p)); }
    void worldBounds(DVec3& lo, DVec3& hi) const override { mShape->worldBounds(lo, hi); }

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

// ---------------------------------------------------------------- scene files

namespace {

using json = nlohmann::json;

/// Reads the text through an iterator that remembers the last character the
/// JSON lexer looked at, so every parsed value gets a byte offset (nlohmann's
/// DOM keeps none, and a message without a line is no help in a long file).
struct TrackingIterator {
    using iterator_category = std::input_iterator_tag;
    using value_type = char;
    using difference_type = std::ptrdiff_t;
    using pointer = const char*;
    using reference = const char&;

    const char* p = nullptr;
    const char** lastRead = nullptr;

    reference operator*() const
    {
        *lastRead = p;
        return *p;
    }
    TrackingIterator& operator++()
    {
        ++p;
        return *this;
    }
    TrackingIterator operator++(int)
    {
        TrackingIterator old = *this;
        ++p;
        return old;
    }
    bool operator==(const TrackingIterator& o) const { return p == o.p; }
    bool operator!=(const TrackingIterator& o) const { return p != o.p; }
};

/// Builds the DOM from SAX events, recording where each value starts: the
/// first token character after the previous event's last one (the lexer may
/// have read one character past a number, never past a string or bracket).
class LocatingBuilder final : public nlohmann::json_sax<json> {
public:
    LocatingBuilder(const char* base, size_t size, const char** cursor) : mBase(base), mSize(size), mCursor(cursor) {}

    json root;
    std::map<std::string, size_t> offsets; ///< value path ("/shapes/0/radius") -> byte offset
    bool failed = false;
    size_t errorOffset = 0;
    std::string errorText;

    bool null() override { return put(json(nullptr)); }
    bool boolean(bool v) override { return put(json(v)); }
    bool number_integer(number_integer_t v) override { return put(json(v)); }
    bool number_unsigned(number_unsigned_t v) override { return put(json(v)); }
    bool number_float(number_float_t v, const string_t&) override { return put(json(v)); }
    bool string(string_t& v) override { return put(json(v)); }
    bool binary(binary_t&) override { return put(json(nullptr)); }
    bool start_object(std::size_t) override { return open(json::object()); }
    bool start_array(std::size_t) override { return open(json::array()); }
    bool key(string_t& k) override
    {
        mFrames.back().key = k;
        mPrevious = here();
        mStarted = true;
        return true;
    }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }
    bool parse_error(std::size_t byte, const std::string&, const nlohmann::detail::exception& e) override
    {
        failed = true;
        errorOffset = byte > 0 ? byte - 1 : 0;
        errorText = e.what();
        return false;
    }

private:
    struct Frame {
        json value;
        std::string path;
        std::string key;
    };

    size_t here() const { return *mCursor ? size_t(*mCursor - mBase) : 0; }
    size_t valueStart() const
    {
        size_t i = mPrevious;
        if (!mStarted) i = 0;
        else if (i < mSize) {
            const char c = mBase[i];
            if (c == '"' || c == '{' || c == '[' || c == ']' || c == '}' || std::isalpha(static_cast<unsigned char>(c)))
                ++i;
        }
        while (i < mSize && (std::isspace(static_cast<unsigned char>(mBase[i])) || mBase[i] == ',' || mBase[i] == ':'))
            ++i;
        return i;
    }
    void advance()
    {
        mPrevious = here();
        mStarted = true;
    }
    std::string childPath() const
    {
        if (mFrames.empty()) return "";
        const Frame& f = mFrames.back();
        return f.path + "/" + (f.value.is_array() ? std::to_string(f.value.size()) : f.key);
    }
    bool put(json v)
    {
        offsets[childPath()] = valueStart();
        advance();
        attach(std::move(v));
        return true;
    }
    bool open(json container)
    {
        const std::string path = childPath();
        offsets[path] = valueStart();
        advance();
        mFrames.push_back({std::move(container), path, {}});
        return true;
    }
    bool close()
    {
        advance();
        json done = std::move(mFrames.back().value);
        mFrames.pop_back();
        attach(std::move(done));
        return true;
    }
    void attach(json v)
    {
        if (mFrames.empty()) root = std::move(v);
        else if (mFrames.back().value.is_array()) mFrames.back().value.push_back(std::move(v));
        else mFrames.back().value[mFrames.back().key] = std::move(v);
    }

    const char* mBase;
    size_t mSize;
    const char** mCursor;
    std::vector<Frame> mFrames;
    size_t mPrevious = 0;
    bool mStarted = false;
};

constexpr int kMaxGroupDepth = 64;
constexpr size_t kMaxLayers = 100000;
// "translate", not "offset": the height field has an "offset" parameter.
const std::vector<std::string> kLayerKeys = {"shape", "group", "op", "color", "palette", "by", "range", "translate"};

class SceneReader {
public:
    SceneReader(const std::string& text, std::string name) : mText(text), mName(std::move(name)) {}

    Scene read(const Colouring& defaults)
    {
        const char* cursor = nullptr;
        LocatingBuilder builder(mText.data(), mText.size(), &cursor);
        TrackingIterator first{mText.data(), &cursor}, last{mText.data() + mText.size(), &cursor};
        json::sax_parse(first, last, &builder, nlohmann::detail::input_format_t::json, true, true);
        mOffsets = std::move(builder.offsets);
        if (builder.failed) {
            // nlohmann's message starts "[json.exception.parse_error.101] parse error at line..": keep its reason only.
            std::string why = builder.errorText;
            const auto colon = why.find(": ", why.find("parse error"));
            if (colon != std::string::npos) why = why.substr(colon + 2);
            fail(builder.errorOffset, "invalid JSON: " + why);
        }
        const json& root = builder.root;
        if (!root.is_object()) failAt("", "a scene file is a JSON object with a \"shapes\" list");
        Scene scene;
        Colouring colouring = defaults;
        for (const auto& [key, value] : root.items()) {
            if (key == "resolution") {
                if (!value.is_number_integer() || value.get<int64_t>() < 1 || value.get<int64_t>() > 65536)
                    failAt("/resolution", "\"resolution\" must be an integer 1..65536");
                scene.resolution = value.get<int>();
            } else if (key != "shapes" && key != "color" && key != "palette" && key != "by" && key != "range") {
                failAt("/" + key, "unknown key \"" + key + "\" (valid: shapes, resolution, color, palette, by, range)");
            }
        }
        readColouring(root, "", colouring);
        if (!root.contains("shapes")) failAt("", "the scene has no \"shapes\" list");
        scene.root = readLayers(root["shapes"], "/shapes", colouring, 0);
        return scene;
    }

private:
    [[noreturn]] void fail(size_t offset, const std::string& message) const
    {
        size_t line = 1, column = 1;
        for (size_t i = 0; i < offset && i < mText.size(); ++i) {
            if (mText[i] == '\n') ++line, column = 1;
            else ++column;
        }
        throw Error(detail::concat(mName, ":", line, ":", column, ": ", message));
    }
    [[noreturn]] void failAt(const std::string& path, const std::string& message) const
    {
        auto it = mOffsets.find(path);
        fail(it == mOffsets.end() ? 0 : it->second, message);
    }

    std::unique_ptr<SceneNode> readLayers(const json& list, const std::string& path, const Colouring& inherited,
                                          int depth)
    {
        if (!list.is_array() || list.empty()) failAt(path, "\"shapes\" must be a non-empty list of shapes");
        if (list.size() > kMaxLayers) failAt(path, detail::concat("more than ", kMaxLayers, " shapes in one list"));
        std::vector<std::unique_ptr<SceneNode>> layers;
        std::vector<CsgOp> ops;
        for (size_t i = 0; i < list.size(); ++i) {
            const std::string at = detail::concat(path, "/", i);
            CsgOp op = CsgOp::Union;
            layers.push_back(readLayer(list[i], at, inherited, depth, op));
            ops.push_back(op);
        }
        return makeLayers(std::move(layers), std::move(ops));
    }

    std::unique_ptr<SceneNode> readLayer(const json& j, const std::string& path, const Colouring& inherited, int depth,
                                         CsgOp& op)
    {
        if (!j.is_object()) failAt(path, "a shape is an object such as {\"shape\": \"sphere\", \"radius\": 0.5}");
        if (j.contains("op")) {
            const json& o = j["op"];
            if (!o.is_string()) failAt(path + "/op", "\"op\" is one of \"union\", \"intersection\", \"difference\"");
            op = guarded(path + "/op", [&] { return parseCsgOp(o.get<std::string>()); });
        }
        Colouring colouring = inherited;
        readColouring(j, path, colouring);
        std::unique_ptr<SceneNode> node;
        if (j.contains("group") == j.contains("shape"))
            failAt(path, "each entry needs exactly one of \"shape\" (a catalogue name) or \"group\" (a list)");
        if (j.contains("group")) {
            if (depth + 1 > kMaxGroupDepth) failAt(path, detail::concat("groups nest deeper than ", kMaxGroupDepth));
            for (const auto& [key, value] : j.items())
                if (std::find(kLayerKeys.begin(), kLayerKeys.end(), key) == kLayerKeys.end())
                    failAt(path + "/" + key,
                           "unknown key \"" + key +
                               "\" in a group (valid: group, op, color, palette, by, range, translate)");
            node = readLayers(j["group"], path + "/group", colouring, depth + 1);
        } else {
            node = readShape(j, path, colouring);
        }
        if (j.contains("translate")) {
            const DVec3 offset = readVec3(j["translate"], path + "/translate", "\"translate\"");
            node = makeTranslated(std::shared_ptr<const SceneNode>(std::move(node)), offset);
        }
        return node;
    }

    std::unique_ptr<SceneNode> readShape(const json& j, const std::string& path, const Colouring& colouring)
    {
        if (!j["shape"].is_string()) failAt(path + "/shape", "\"shape\" must be a shape name string");
        const std::string name = j["shape"].get<std::string>();
        ShapeParams params;
        for (const auto& [key, value] : j.items()) {
            if (std::find(kLayerKeys.begin(), kLayerKeys.end(), key) != kLayerKeys.end()) continue;
            const std::string at = path + "/" + key;
            std::vector<double> numbers;
            if (value.is_number()) numbers.push_back(value.get<double>());
            else if (value.is_array())
                for (size_t i = 0; i < value.size(); ++i) {
                    if (!value[i].is_number()) failAt(detail::concat(at, "/", i), "\"" + key + "\" must hold numbers");
                    numbers.push_back(value[i].get<double>());
                }
            else failAt(at, "\"" + key + "\" must be a number or a list of numbers");
            params[key] = numbers;
        }
        // makeShape checks names, parameter names, counts and ranges; point the
        // message at the offending key where there is one.
        try {
            return makeLeaf(makeShape(name, params), colouring);
        } catch (const UsageError& e) {
            const std::string msg = e.what();
            for (const auto& [key, v] : params)
                if (msg.find("'" + key + "'") != std::string::npos) failAt(path + "/" + key, msg);
            failAt(path + "/shape", msg);
        }
    }

    void readColouring(const json& j, const std::string& path, Colouring& c)
    {
        if (j.contains("color")) {
            c.colour = readColour(j["color"], path + "/color");
            c.by = ColourBy::Constant;
        }
        if (j.contains("palette")) {
            const json& p = j["palette"];
            if (p.is_string()) {
                c.palette = guarded(path + "/palette", [&] { return Palette::named(p.get<std::string>()); });
            } else if (p.is_array() && !p.empty() && p.size() <= 256) {
                std::vector<Rgba8> stops;
                for (size_t i = 0; i < p.size(); ++i)
                    stops.push_back(readColour(p[i], detail::concat(path, "/palette/", i)));
                c.palette = Palette(std::move(stops));
            } else {
                failAt(path + "/palette", "\"palette\" is a name or a list of 1..256 colours");
            }
            if (c.by == ColourBy::Constant) c.by = ColourBy::Y; // a palette alone colours by height
            Colouring::defaultRange(c.by, c.lo, c.hi);
        }
        if (j.contains("by")) {
            if (!j["by"].is_string()) failAt(path + "/by", "\"by\" is one of x, y, z, height, radius, density");
            c.by = guarded(path + "/by", [&] { return Colouring::parseBy(j["by"].get<std::string>()); });
            if (c.palette.empty()) c.palette = Palette::named("heat");
            Colouring::defaultRange(c.by, c.lo, c.hi);
        }
        if (j.contains("range")) {
            const json& r = j["range"];
            if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number() ||
                !(r[1].get<double>() > r[0].get<double>()))
                failAt(path + "/range", "\"range\" is [lo, hi] with lo < hi");
            c.lo = r[0].get<double>();
            c.hi = r[1].get<double>();
        }
    }

    Rgba8 readColour(const json& v, const std::string& path)
    {
        if (v.is_string()) {
            const std::string s = v.get<std::string>();
            auto hex = [](char ch) { return std::isxdigit(static_cast<unsigned char>(ch)) != 0; };
            if ((s.size() == 7 || s.size() == 9) && s[0] == '#' && std::all_of(s.begin() + 1, s.end(), hex)) {
                const uint32_t rgb = uint32_t(std::stoul(s.substr(1, 6), nullptr, 16));
                const uint8_t a = s.size() == 9 ? uint8_t(std::stoul(s.substr(7, 2), nullptr, 16)) : 255;
                return Rgba8(uint8_t(rgb >> 16), uint8_t(rgb >> 8), uint8_t(rgb), a);
            }
        } else if (v.is_array() && (v.size() == 3 || v.size() == 4)) {
            uint8_t c[4] = {0, 0, 0, 255};
            bool ok = true;
            for (size_t i = 0; i < v.size(); ++i) {
                ok = ok && v[i].is_number_integer() && v[i].get<int64_t>() >= 0 && v[i].get<int64_t>() <= 255;
                if (ok) c[i] = uint8_t(v[i].get<int64_t>());
            }
            if (ok) return Rgba8(c[0], c[1], c[2], c[3]);
        }
        failAt(path, "a colour is \"#rrggbb\", \"#rrggbbaa\" or [r, g, b] / [r, g, b, a] with integers 0..255");
    }

    DVec3 readVec3(const json& v, const std::string& path, const std::string& what)
    {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
            failAt(path, what + " is [x, y, z]");
        const DVec3 r(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
        if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z)) failAt(path, what + " must be finite");
        return r;
    }

    /// Runs a parser that throws UsageError and re-throws it located at `path`.
    template <class F>
    auto guarded(const std::string& path, F&& f) -> decltype(f())
    {
        try {
            return f();
        } catch (const UsageError& e) {
            failAt(path, e.what());
        }
    }

    const std::string& mText;
    std::string mName;
    std::map<std::string, size_t> mOffsets;
};

} // namespace

Scene parseSceneText(const std::string& text, const std::string& name, const Colouring& defaultColouring)
{
    return SceneReader(text, name).read(defaultColouring);
}

Scene loadSceneFile(const std::string& path, const Colouring& defaultColouring)
{
    std::ifstream in(path, std::ios::binary);
    VDBVOX_CHECK(in, path, ": cannot open the scene file");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    VDBVOX_CHECK(size >= 0 && size <= (64 << 20), path, ": a scene file over 64 MiB is not a scene description");
    in.seekg(0);
    std::string text(size_t(size), '\0');
    in.read(text.data(), size);
    VDBVOX_CHECK(in.gcount() == size, path, ": read failed");
    return parseSceneText(text, path, defaultColouring);
}

// ---------------------------------------------------------------- --shape specs

std::shared_ptr<const SceneNode> parseShapeSpecs(const std::vector<std::string>& specs, const Colouring& defaults)
{
    if (specs.empty()) throw UsageError("no --shape given");
    std::vector<std::unique_ptr<SceneNode>> layers;
    std::vector<CsgOp> ops;
    for (const std::string& spec : specs) {
        const auto colon = spec.find(':');
        const std::string name = spec.substr(0, colon);
        const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
        CsgOp op = CsgOp::Union;
        Colouring c = defaults;
        std::string numeric;
        try {
            std::stringstream list(rest);
            std::string item;
            std::string palette, by, range;
            while (std::getline(list, item, ',')) {
                const auto eq = item.find('=');
                const std::string key = item.substr(0, eq), value = eq == std::string::npos ? "" : item.substr(eq + 1);
                if (key == "op") op = parseCsgOp(value);
                else if (key == "color") {
                    std::vector<int> ch;
                    std::stringstream vs(value);
                    std::string part;
                    while (std::getline(vs, part, ';')) {
                        char* end = nullptr;
                        const long v = std::strtol(part.c_str(), &end, 10);
                        if (part.empty() || *end || v < 0 || v > 255)
                            throw UsageError("color is r;g;b[;a] with integers 0..255, got '" + value + "'");
                        ch.push_back(int(v));
                    }
                    if (ch.size() != 3 && ch.size() != 4) throw UsageError("color is r;g;b[;a], got '" + value + "'");
                    c.colour =
                        Rgba8(uint8_t(ch[0]), uint8_t(ch[1]), uint8_t(ch[2]), uint8_t(ch.size() == 4 ? ch[3] : 255));
                    c.by = ColourBy::Constant;
                } else if (key == "palette") palette = value;
                else if (key == "by") by = value;
                else if (key == "range") range = value;
                else numeric += (numeric.empty() ? "" : ",") + item;
            }
            if (!palette.empty()) {
                c.palette = Palette::named(palette);
                if (c.by == ColourBy::Constant) c.by = ColourBy::Y;
                Colouring::defaultRange(c.by, c.lo, c.hi);
            }
            if (!by.empty()) {
                c.by = Colouring::parseBy(by);
                if (c.palette.empty()) c.palette = Palette::named("heat");
                Colouring::defaultRange(c.by, c.lo, c.hi);
            }
            if (!range.empty()) {
                const ShapeParams r = parseShapeParams("range=" + range);
                if (r.at("range").size() != 2 || !(r.at("range")[1] > r.at("range")[0]))
                    throw UsageError("range is lo;hi with lo < hi");
                c.lo = r.at("range")[0];
                c.hi = r.at("range")[1];
            }
            layers.push_back(makeLeaf(makeShape(name, parseShapeParams(numeric)), c));
        } catch (const UsageError& e) {
            throw UsageError("--shape '" + spec + "': " + e.what());
        }
        ops.push_back(op);
    }
    return makeLayers(std::move(layers), std::move(ops));
}

// ---------------------------------------------------------------- generation

namespace {

/// The index box of `extent` that can contain voxels inside a world box.
CoordBBox candidateBox(const DVec3& lo, const DVec3& hi, const Transform& xform, const CoordBBox& extent)
{
    if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) return CoordBBox();
    const DVec3 ilo = xform.worldToIndex(lo), ihi = xform.worldToIndex(hi);
    CoordBBox box;
    for (int a = 0; a < 3; ++a) {
        // A voxel is inside when its centre (i + 0.5) is; widen by one for rounding.
        const double l = std::floor(ilo[a] - 0.5) - 1.0, h = std::ceil(ihi[a] - 0.5) + 1.0;
        const double cl = std::max(l, double(extent.min[a])), ch = std::min(h, double(extent.max[a]));
        if (!(cl <= ch)) return CoordBBox();
        (a == 0 ? box.min.x : a == 1 ? box.min.y : box.min.z) = int32_t(cl);
        (a == 0 ? box.max.x : a == 1 ? box.max.y : box.max.z) = int32_t(ch);
    }
    return box;
}

CoordBBox candidateBox(const SceneNode& scene, const Transform& xform, const CoordBBox& extent)
{
    DVec3 lo, hi;
    scene.worldBounds(lo, hi);
    return candidateBox(lo, hi, xform, extent);
}

/// A leaf over a borrowed shape (the single-shape generateInto overload).
class BorrowedShape final : public SceneNode {
public:
    BorrowedShape(const Shape& s, Rgba8 c) : mShape(s), mColour(c) {}
    double signedDistance(const DVec3& p) const override { return mShape.signedDistance(p); }
    Rgba8 colourAt(const DVec3&) const override { return mColour; }
    void worldBounds(DVec3& lo, DVec3& hi) const override { mShape.worldBounds(lo, hi); }

private:
    const Shape& mShape;
    Rgba8 mColour;
};

} // namespace

uint64_t estimateSceneVoxels(const SceneNode& scene, const Transform& xform, const CoordBBox& extent)
{
    return uint64_t(candidateBox(scene, xform, extent).volume());
}

uint64_t estimateShapeVoxels(const Shape& shape, const Transform& xform, int res)
{
    return estimateSceneVoxels(BorrowedShape(shape, Rgba8()), xform, CoordBBox::fromDim(res, res, res));
}

GenerateStats generateInto(Volume& volume, const SceneNode& scene, int threads, bool erase)
{
    const auto start = std::chrono::steady_clock::now();
    GenerateStats stats;
    const CoordBBox box = candidateBox(scene, volume.transform(), volume.extent());
    if (box.empty()) return stats;
    const Transform xform = volume.transform();

    // Slabs of constant x, evaluated in parallel a chunk at a time and
    // inserted in x order: the batches arrive sorted, the result does not depend
    // on scheduling, and the staging memory stays bounded by one chunk.
    const int workers = threads > 0 ? threads : hardwareThreads();
    const int32_t chunk = std::max<int32_t>(8, 4 * workers);
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    std::vector<std::vector<VoxelRecord>> slabs(static_cast<size_t>(chunk));
    Progress progress("generating", uint64_t(box.dim(0)));
    for (int32_t x0 = box.min.x; x0 <= box.max.x; x0 += chunk) {
        const int32_t x1 = int32_t(std::min<int64_t>(int64_t(x0) + chunk - 1, box.max.x));
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int32_t>(x0, x1 + 1), [&](const tbb::blocked_range<int32_t>& r) {
                for (int32_t x = r.begin(); x != r.end(); ++x) {
                    auto& slab = slabs[size_t(x - x0)];
                    slab.clear();
                    for (int32_t y = box.min.y; y <= box.max.y; ++y)
                        for (int32_t z = box.min.z; z <= box.max.z; ++z) {
                            const Coord c(x, y, z);
                            const DVec3 p = xform.voxelCenter(c);
                            if (scene.signedDistance(p) <= 0.0)
                                slab.push_back({c, erase ? Rgba8() : scene.colourAt(p).normalized()});
                        }
                }
            });
        });
        for (int32_t x = x0; x <= x1; ++x) {
            const auto& slab = slabs[size_t(x - x0)];
            volume.insertBatch(slab.data(), slab.size());
            stats.voxelsSet += slab.size();
        }
        progress.advance(uint64_t(x1 - x0 + 1));
        if (x1 == box.max.x) break; // x0 += chunk would overflow at INT32_MAX
    }
    progress.finish();
    stats.voxelsEvaluated = uint64_t(box.volume());
    stats.milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

GenerateStats generateInto(Volume& volume, const Shape& shape, Rgba8 colour, int threads)
{
    // alpha 0 carves: the shape's voxels are erased
    return generateInto(volume, BorrowedShape(shape, colour.normalized()), threads, colour.isEmpty());
}

} // namespace vdbvox
