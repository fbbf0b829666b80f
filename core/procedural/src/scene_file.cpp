// scene_file.cpp — JSON scene files with line:column errors, through nlohmann's SAX
// interface (host).
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/base/error.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace vdbvox {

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

} // namespace vdbvox
