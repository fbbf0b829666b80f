// shape_spec.cpp — `--shape` specs folded into a scene (host).
#include "vdbvox/procedural/shape_spec.h"
#include "vdbvox/base/error.h"
#include "vdbvox/procedural/shapes.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_node.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace vdbvox {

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

} // namespace vdbvox
