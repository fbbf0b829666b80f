// mesh_io.cpp — OBJ/MTL, PLY, OFF and STL readers with located errors (host).
#include "vdbvox/mesh/mesh_io.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/image/image.h"
#include "vdbvox/base/memory_budget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace vdbvox {

namespace fs = std::filesystem;

void Mesh::bounds(DVec3& lo, DVec3& hi) const
{
    lo = DVec3(std::numeric_limits<double>::infinity());
    hi = -lo;
    if (triangles.empty()) { // a point cloud: every point counts
        for (const DVec3& p : positions) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        return;
    }
    for (const auto& t : triangles)
        for (uint32_t i : t) {
            lo = glm::min(lo, positions[i]);
            hi = glm::max(hi, positions[i]);
        }
}

namespace {

/// "<file>:<line>: <message>".
[[noreturn]] void failAt(const std::string& path, size_t line, const std::string& message)
{
    throw Error(detail::concat(path, ":", line, ": ", message));
}

double parseNumber(const std::string& token, const std::string& path, size_t line, const char* what)
{
    size_t used = 0;
    double v = 0.0;
    try {
        v = std::stod(token, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != token.size())
        failAt(path, line, detail::concat("expected a number for ", what, ", got '", token, "'"));
    if (!std::isfinite(v)) failAt(path, line, detail::concat(what, " is not finite ('", token, "')"));
    return v;
}

void addTriangle(Mesh& m, uint32_t a, uint32_t b, uint32_t c, int32_t material,
                 const std::array<uint32_t, 3>& texcoords = {kNoTexcoord, kNoTexcoord, kNoTexcoord})
{
    if (a == b || b == c || a == c) {
        ++m.skippedTriangles;
        return;
    }
    m.triangles.push_back({a, b, c});
    m.triangleMaterial.push_back(material);
    const bool textured = texcoords[0] != kNoTexcoord;
    if (textured && m.triangleTexcoords.size() + 1 < m.triangles.size())
        m.triangleTexcoords.resize(m.triangles.size() - 1, {kNoTexcoord, kNoTexcoord, kNoTexcoord});
    if (textured || !m.triangleTexcoords.empty()) m.triangleTexcoords.push_back(texcoords);
}

/// Fans a polygon (already resolved to vertex indices) into triangles;
/// `uv` holds its texture-coordinate indices or is empty.
void addPolygon(Mesh& m, const std::vector<uint32_t>& poly, int32_t material, const std::vector<uint32_t>& uv = {})
{
    for (size_t i = 2; i < poly.size(); ++i) {
        if (uv.size() == poly.size())
            addTriangle(m, poly[0], poly[i - 1], poly[i], material, {uv[0], uv[i - 1], uv[i]});
        else addTriangle(m, poly[0], poly[i - 1], poly[i], material);
    }
}

/// Loads a map_Kd image as 8-bit texels (its stored values; the same
/// convention as Kd bytes).  Throws vdbvox::Error.
std::shared_ptr<const Texture> loadTexture(const std::string& file)
{
    // Only image files by name: OpenImageIO would otherwise try every plugin
    // on whatever the .mtl names (a folder, the .obj itself), and some
    // plugins allocate without bound on garbage.
    static const char* const kImageExtensions[] = {".png",  ".jpg", ".jpeg", ".tga", ".bmp", ".tif",
                                                   ".tiff", ".exr", ".hdr",  ".gif", ".ppm", ".webp"};
    const std::string ext = lowerExtension(file);
    bool image = false;
    for (const char* e : kImageExtensions) image = image || ext == e;
    if (file.find('\0') != std::string::npos || !image)
        throw Error("'" + fs::path(file).filename().string() +
                    "' is not an image file name (.png .jpg .tga .bmp .tif .exr .hdr .gif .ppm .webp)");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw Error(file + ": no such file");
    int w = 0, h = 0;
    Image::dimensions(file, w, h);
    MemoryBudget::process().require(uint64_t(w) * uint64_t(h) * (sizeof(Vec4) + sizeof(Rgba8)),
                                    detail::concat("the ", w, "x", h, " texture ", file));
    const Image img = Image::read(file);
    auto t = std::make_shared<Texture>();
    t->width = img.width();
    t->height = img.height();
    t->texels.reserve(img.pixels().size());
    for (const Vec4& p : img.pixels())
        t->texels.push_back(Rgba8::fromFloat(linearToSrgb(p.x), linearToSrgb(p.y), linearToSrgb(p.z), p.w));
    return t;
}

// ----------------------------------------------------------------- OBJ + MTL

void loadMtl(const std::string& path, std::vector<Material>& out, std::map<std::string, int32_t>& byName,
             std::vector<std::string>& warnings)
{
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open the material library");
    std::string line;
    size_t lineNo = 0;
    Material* current = nullptr;
    while (std::getline(in, line)) {
        ++lineNo;
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key) || key[0] == '#') continue;
        if (key == "newmtl") {
            std::string name;
            ss >> name;
            byName[name] = int32_t(out.size());
            Material material;
            material.name = name;
            out.push_back(material);
            current = &out.back();
        } else if (!current) {
            continue;
        } else if (key == "Kd") {
            std::string r, g, b;
            ss >> r >> g >> b;
            const double kr = parseNumber(r, path, lineNo, "Kd red"), kg = parseNumber(g, path, lineNo, "Kd green"),
                         kb = parseNumber(b, path, lineNo, "Kd blue");
            current->diffuse = Rgba8::fromFloat(float(kr), float(kg), float(kb), current->diffuse.af());
        } else if (key == "d" || key == "Tr") {
            std::string v;
            ss >> v;
            double d = parseNumber(v, path, lineNo, key.c_str());
            if (key == "Tr") d = 1.0 - d;
            d = std::clamp(d, 1.0 / 255.0, 1.0); // a fully transparent material would make no voxel
            current->diffuse =
                Rgba8::fromFloat(current->diffuse.rf(), current->diffuse.gf(), current->diffuse.bf(), float(d));
        } else if (key == "map_Kd") {
            std::string rest;
            std::getline(ss, rest);
            // Options ("-s 1 1 1 -bm 0.5 file.png") precede the file name: take the last word.
            const auto last = rest.find_last_of(" \t");
            const std::string name = last == std::string::npos ? rest : rest.substr(last + 1);
            current->diffuseTexture = name;
            const std::string file = (fs::path(path).parent_path() / name).string();
            try {
                current->texture = loadTexture(file);
            } catch (const Error& e) {
                warnings.push_back(detail::concat(path, ":", lineNo, ": texture '", name, "' cannot be used (",
                                                  e.what(), "); material '", current->name, "' keeps its Kd colour"));
            }
        }
    }
}

/// Resolves an OBJ index (1-based, or negative = relative to the end).
uint32_t objIndex(const std::string& token, size_t count, const std::string& path, size_t line)
{
    const std::string first = token.substr(0, token.find('/'));
    long long v = 0;
    size_t used = 0;
    try {
        v = std::stoll(first, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != first.size() || v == 0)
        failAt(path, line, "expected a vertex index (1-based or negative), got '" + token + "'");
    const long long resolved = v > 0 ? v - 1 : (long long)(count) + v;
    if (resolved < 0 || resolved >= (long long)(count))
        failAt(path, line, detail::concat("vertex index ", v, " is out of range (", count, " vertices so far)"));
    return uint32_t(resolved);
}

Mesh loadObj(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw FileError(path + ": cannot open for reading");
    Mesh m;
    std::map<std::string, int32_t> materialByName;
    int32_t currentMaterial = -1;
    std::string line, logical;
    size_t lineNo = 0, startLine = 0;
    std::vector<uint32_t> poly, polyUv;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (logical.empty()) startLine = lineNo;
        if (!line.empty() && line.back() == '\\') { // continuation
            line.pop_back();
            logical += line + " ";
            continue;
        }
        logical += line;
        std::istringstream ss(logical);
        logical.clear();
        std::string key;
        if (!(ss >> key) || key[0] == '#') continue;
        if (key == "v") {
            std::string x, y, z;
            if (!(ss >> x >> y >> z)) failAt(path, startLine, "a vertex needs three coordinates");
            m.positions.emplace_back(parseNumber(x, path, startLine, "x"), parseNumber(y, path, startLine, "y"),
                                     parseNumber(z, path, startLine, "z"));
            // Optional per-vertex colour "v x y z r g b" (a common extension).
            std::string r, g, b;
            if (ss >> r >> g >> b) {
                m.vertexColours.resize(m.positions.size() - 1, kDefaultMeshColour);
                m.vertexColours.push_back(Rgba8::fromFloat(float(parseNumber(r, path, startLine, "red")),
                                                           float(parseNumber(g, path, startLine, "green")),
                                                           float(parseNumber(b, path, startLine, "blue")), 1.0f));
            } else if (!m.vertexColours.empty()) {
                m.vertexColours.push_back(kDefaultMeshColour);
            }
        } else if (key == "vt") {
            std::string u, v;
            if (!(ss >> u)) failAt(path, startLine, "a texture coordinate needs u (and v)");
            if (!(ss >> v)) v = "0";
            m.texcoords.emplace_back(float(parseNumber(u, path, startLine, "u")),
                                     float(parseNumber(v, path, startLine, "v")));
        } else if (key == "f") {
            poly.clear();
            polyUv.clear();
            std::string tok;
            bool allUv = true;
            while (ss >> tok) {
                poly.push_back(objIndex(tok, m.positions.size(), path, startLine));
                // "v/vt[/vn]": the texture index, when present, is the second field.
                const auto slash = tok.find('/');
                const std::string vt =
                    slash == std::string::npos ? "" : tok.substr(slash + 1, tok.find('/', slash + 1) - slash - 1);
                // Without any vt lines the indices mean nothing to us (some
                // exporters write them anyway): ignore them rather than refuse.
                if (vt.empty() || m.texcoords.empty()) allUv = false;
                else polyUv.push_back(objIndex(vt, m.texcoords.size(), path, startLine));
            }
            if (poly.size() < 3)
                failAt(path, startLine, detail::concat("a face needs at least 3 vertices, got ", poly.size()));
            addPolygon(m, poly, currentMaterial, allUv ? polyUv : std::vector<uint32_t>{});
        } else if (key == "mtllib") {
            std::string rest;
            std::getline(ss, rest);
            rest.erase(0, rest.find_first_not_of(" \t"));
            const std::string mtl = (fs::path(path).parent_path() / rest).string();
            try {
                loadMtl(mtl, m.materials, materialByName, m.warnings);
            } catch (const Error& e) {
                m.warnings.push_back(std::string(e.what()) + " (using the default colour)");
            }
        } else if (key == "usemtl") {
            std::string name;
            ss >> name;
            const auto it = materialByName.find(name);
            currentMaterial = it == materialByName.end() ? -1 : it->second;
        }
    }
    if (!m.vertexColours.empty()) m.vertexColours.resize(m.positions.size(), kDefaultMeshColour);
    if (!m.triangleTexcoords.empty())
        m.triangleTexcoords.resize(m.triangles.size(), {kNoTexcoord, kNoTexcoord, kNoTexcoord});
    return m;
}

// ----------------------------------------------------------------------- OFF

Mesh loadOff(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw FileError(path + ": cannot open for reading");
    Mesh m;
    size_t lineNo = 0;
    std::string line;
    auto nextLine = [&](std::istringstream& ss) {
        while (std::getline(in, line)) {
            ++lineNo;
            const auto hash = line.find('#');
            if (hash != std::string::npos) line.erase(hash);
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            ss = std::istringstream(line);
            return true;
        }
        return false;
    };
    std::istringstream ss;
    if (!nextLine(ss)) failAt(path, lineNo, "empty file, expected the OFF header");
    std::string magic;
    ss >> magic;
    const bool colourOff = magic == "COFF";
    if (magic != "OFF" && magic != "COFF")
        failAt(path, lineNo, "expected 'OFF' on the first line, got '" + magic + "'");
    long long nv = -1, nf = -1, ne = 0;
    if (!(ss >> nv)) { // counts on the next line
        if (!nextLine(ss)) failAt(path, lineNo, "missing the vertex/face counts");
        ss >> nv;
    }
    if (!(ss >> nf >> ne) || nv < 0 || nf < 0) failAt(path, lineNo, "expected 'vertices faces edges' counts");
    if (nv > (1ll << 31) || nf > (1ll << 31)) failAt(path, lineNo, "counts exceed 2^31");
    // The header's count is a claim: reserve no more than the file could
    // hold (a vertex line is at least "0 0 0\n"), so a forged count cannot
    // allocate gigabytes before the reader finds the file short.
    std::error_code sizeError;
    const uint64_t fileBytes = fs::file_size(path, sizeError);
    m.positions.reserve(size_t(std::min<uint64_t>(uint64_t(nv), sizeError ? 0 : fileBytes / 6)));
    for (long long i = 0; i < nv; ++i) {
        if (!nextLine(ss)) failAt(path, lineNo, detail::concat("file ends after ", i, " of ", nv, " vertices"));
        std::string x, y, z;
        if (!(ss >> x >> y >> z)) failAt(path, lineNo, "a vertex needs three coordinates");
        m.positions.emplace_back(parseNumber(x, path, lineNo, "x"), parseNumber(y, path, lineNo, "y"),
                                 parseNumber(z, path, lineNo, "z"));
        if (colourOff) {
            double r = 0, g = 0, b = 0, a = 255;
            ss >> r >> g >> b;
            if (!(ss >> a)) a = 255;
            const bool unit = r <= 1.0 && g <= 1.0 && b <= 1.0;
            const double s = unit ? 255.0 : 1.0;
            m.vertexColours.push_back(
                Rgba8(uint8_t(std::clamp(r * s, 0.0, 255.0)), uint8_t(std::clamp(g * s, 0.0, 255.0)),
                      uint8_t(std::clamp(b * s, 0.0, 255.0)), uint8_t(std::clamp(a, 1.0, 255.0))));
        }
    }
    std::vector<uint32_t> poly;
    // Face colours (after the indices, as OFF allows: r g b [a], integers
    // 0..255 or decimals 0..1) become one flat material per colour.
    std::map<uint32_t, int32_t> materialOfColour;
    bool warnedColourMap = false;
    for (long long i = 0; i < nf; ++i) {
        if (!nextLine(ss)) failAt(path, lineNo, detail::concat("file ends after ", i, " of ", nf, " faces"));
        long long n = 0;
        if (!(ss >> n) || n < 3) failAt(path, lineNo, "a face needs a vertex count of at least 3");
        poly.clear();
        for (long long k = 0; k < n; ++k) {
            long long idx = -1;
            if (!(ss >> idx)) failAt(path, lineNo, detail::concat("face lists fewer than its ", n, " vertices"));
            if (idx < 0 || idx >= nv)
                failAt(path, lineNo, detail::concat("vertex index ", idx, " is out of range 0..", nv - 1));
            poly.push_back(uint32_t(idx));
        }
        std::vector<std::string> colour;
        for (std::string token; ss >> token;) colour.push_back(token);
        int32_t material = -1;
        if (colour.size() == 3 || colour.size() == 4) {
            const bool bytes = std::all_of(colour.begin(), colour.end(), [](const std::string& t) {
                return t.find_first_not_of("0123456789") == std::string::npos;
            });
            uint8_t c[4] = {0, 0, 0, 255};
            for (size_t k = 0; k < colour.size(); ++k) {
                const double v = parseNumber(colour[k], path, lineNo, "a face colour component");
                if (v < 0.0 || v > (bytes ? 255.0 : 1.0))
                    failAt(path, lineNo,
                           detail::concat("face colour component ", colour[k], " is outside ",
                                          bytes ? "0..255 (integers)" : "0..1 (decimals)"));
                c[k] = uint8_t(std::lround(bytes ? v : v * 255.0));
            }
            const Rgba8 rgba(c[0], c[1], c[2], std::max<uint8_t>(c[3], 1));
            auto [it, added] = materialOfColour.emplace(rgba.packed(), int32_t(m.materials.size()));
            if (added) {
                Material mat;
                mat.name = detail::concat("off_face_", int(c[0]), "_", int(c[1]), "_", int(c[2]), "_", int(c[3]));
                mat.diffuse = rgba;
                m.materials.push_back(mat);
            }
            material = it->second;
        } else if (colour.size() == 1 && !warnedColourMap) {
            m.warnings.push_back(detail::concat(path, ":", lineNo,
                                                ": face colours given as colour-map indices are not supported "
                                                "(using the default colour)"));
            warnedColourMap = true;
        } else if (colour.size() == 2 || colour.size() > 4) {
            failAt(path, lineNo,
                   detail::concat("after its ", n, " vertex indices a face takes a colour (r g b [a]), got ",
                                  colour.size(), " more values"));
        }
        addPolygon(m, poly, material);
    }
    return m;
}

// ----------------------------------------------------------------------- STL

Mesh loadStl(const std::string& path)
{
    BinaryReader in(path);
    Mesh m;
    const size_t size = in.size();
    bool binary = false;
    if (size >= 84) {
        uint32_t n = 0;
        std::memcpy(&n, in.data() + 80, 4);
        binary = uint64_t(84) + uint64_t(n) * 50 == size;
    }
    if (!binary && (size < 5 || std::strncmp(reinterpret_cast<const char*>(in.data()), "solid", 5) != 0))
        in.fail(0, "neither a binary STL (size must be 84 + 50 x triangles) nor an ascii one (starts with 'solid')");
    // STL repeats vertices per triangle; weld exact duplicates so the mesh is indexed.
    std::map<std::array<double, 3>, uint32_t> weld;
    auto vertex = [&](const DVec3& p) {
        const std::array<double, 3> k{p.x, p.y, p.z};
        auto it = weld.find(k);
        if (it != weld.end()) return it->second;
        const uint32_t id = uint32_t(m.positions.size());
        m.positions.push_back(p);
        weld.emplace(k, id);
        return id;
    };
    if (binary) {
        uint32_t n = 0;
        std::memcpy(&n, in.data() + 80, 4);
        for (uint32_t t = 0; t < n; ++t) {
            const uint8_t* rec = in.data() + 84 + size_t(t) * 50;
            uint32_t ids[3];
            for (int v = 0; v < 3; ++v) {
                float c[3];
                std::memcpy(c, rec + 12 + 12 * v, 12);
                for (float f : c)
                    if (!std::isfinite(f))
                        in.fail(84 + size_t(t) * 50 + 12 + 12 * size_t(v), "vertex coordinate is not finite");
                ids[v] = vertex(DVec3(c[0], c[1], c[2]));
            }
            addTriangle(m, ids[0], ids[1], ids[2], -1);
        }
        return m;
    }
    std::istringstream text(std::string(reinterpret_cast<const char*>(in.data()), size));
    std::string line;
    size_t lineNo = 0;
    uint32_t ids[3];
    int count = 0;
    while (std::getline(text, line)) {
        ++lineNo;
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key)) continue;
        if (key == "vertex") {
            std::string x, y, z;
            if (!(ss >> x >> y >> z)) failAt(path, lineNo, "a vertex needs three coordinates");
            if (count >= 3) failAt(path, lineNo, "more than three vertices in a facet");
            ids[count++] = vertex(DVec3(parseNumber(x, path, lineNo, "x"), parseNumber(y, path, lineNo, "y"),
                                        parseNumber(z, path, lineNo, "z")));
        } else if (key == "endloop") {
            if (count != 3) failAt(path, lineNo, detail::concat("a facet needs 3 vertices, got ", count));
            addTriangle(m, ids[0], ids[1], ids[2], -1);
            count = 0;
        }
    }
    return m;
}

// ----------------------------------------------------------------------- PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool plyType(const std::string& name, PlyType& t)
{
    static const std::map<std::string, PlyType> types = {
        {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
        {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
        {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
        {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
        {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
        {"float64", PlyType::Float64}};
    const auto it = types.find(name);
    if (it == types.end()) return false;
    t = it->second;
    return true;
}

size_t plySize(PlyType t)
{
    switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
    }
    return 0;
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::Float32;
    bool isList = false;
    PlyType countType = PlyType::UInt8;
};

struct PlyElement {
    std::string name;
    uint64_t count = 0;
    std::vector<PlyProperty> properties;
};

/// Reads PLY values from ascii tokens or binary bytes, with located errors.
class PlySource {
public:
    PlySource(const BinaryReader& in, size_t offset, int format, const std::string& path)
        : mIn(in), mOffset(offset), mFormat(format), mPath(path)
    {}

    /// Bytes not read yet.
    size_t remaining() const { return mIn.size() - std::min(mIn.size(), mOffset); }

    double read(PlyType t)
    {
        if (mFormat == 0) return readAscii();
        const size_t n = plySize(t);
        if (mOffset + n > mIn.size())
            mIn.fail(mOffset, detail::concat("file truncated: expected ", n, " more bytes of PLY data"));
        uint8_t b[8];
        std::memcpy(b, mIn.data() + mOffset, n);
        if (mFormat == 2) std::reverse(b, b + n); // big-endian file on a little-endian host
        mOffset += n;
        switch (t) {
        case PlyType::Int8: return double(int8_t(b[0]));
        case PlyType::UInt8: return double(b[0]);
        case PlyType::Int16: {
            int16_t v;
            std::memcpy(&v, b, 2);
            return double(v);
        }
        case PlyType::UInt16: {
            uint16_t v;
            std::memcpy(&v, b, 2);
            return double(v);
        }
        case PlyType::Int32: {
            int32_t v;
            std::memcpy(&v, b, 4);
            return double(v);
        }
        case PlyType::UInt32: {
            uint32_t v;
            std::memcpy(&v, b, 4);
            return double(v);
        }
        case PlyType::Float32: {
            float v;
            std::memcpy(&v, b, 4);
            return double(v);
        }
        case PlyType::Float64: {
            double v;
            std::memcpy(&v, b, 8);
            return v;
        }
        }
        return 0.0;
    }
    /// Where errors point: a line for ascii, a byte for binary.
    std::string where() const
    {
        return mFormat == 0 ? detail::concat("line ", mLine) : detail::concat("byte ", mOffset);
    }
    [[noreturn]] void fail(const std::string& message) const { throw Error(mPath + ": " + where() + ": " + message); }

private:
    double readAscii()
    {
        const uint8_t* d = mIn.data();
        const size_t n = mIn.size();
        while (mOffset < n && std::isspace(d[mOffset])) {
            if (d[mOffset] == '\n') ++mLine;
            ++mOffset;
        }
        const size_t start = mOffset;
        while (mOffset < n && !std::isspace(d[mOffset])) ++mOffset;
        if (start == mOffset) fail("file ends before all elements were read");
        const std::string tok(reinterpret_cast<const char*>(d) + start, mOffset - start);
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        if (end != tok.c_str() + tok.size()) fail("expected a number, got '" + tok + "'");
        return v;
    }

    const BinaryReader& mIn;
    size_t mOffset;
    int mFormat; ///< 0 ascii, 1 little-endian, 2 big-endian
    std::string mPath;

public:
    size_t mLine = 0;
};

Mesh loadPly(const std::string& path)
{
    BinaryReader in(path);
    const std::string head(reinterpret_cast<const char*>(in.data()), std::min<size_t>(in.size(), 1 << 16));
    if (head.compare(0, 3, "ply") != 0) in.fail(0, "not a PLY file: it must start with 'ply'");
    const size_t endHeader = head.find("end_header");
    if (endHeader == std::string::npos) in.fail(0, "no 'end_header' line in the first 64 KiB");
    std::istringstream header(head.substr(0, endHeader));
    std::string line;
    size_t lineNo = 0;
    int format = -1;
    std::vector<PlyElement> elements;
    while (std::getline(header, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream ss(line);
        std::string key;
        if (!(ss >> key)) continue;
        if (key == "format") {
            std::string f;
            ss >> f;
            format = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
            if (format < 0) failAt(path, lineNo, "unknown PLY format '" + f + "'");
        } else if (key == "element") {
            PlyElement e;
            long long count = -1;
            if (!(ss >> e.name >> count) || count < 0) failAt(path, lineNo, "expected 'element NAME COUNT'");
            if (count > (1ll << 31)) failAt(path, lineNo, "element count exceeds 2^31");
            e.count = uint64_t(count);
            elements.push_back(e);
        } else if (key == "property") {
            if (elements.empty()) failAt(path, lineNo, "a property before any element");
            PlyProperty p;
            std::string t;
            ss >> t;
            if (t == "list") {
                std::string ct, vt;
                ss >> ct >> vt >> p.name;
                p.isList = true;
                if (!plyType(ct, p.countType) || !plyType(vt, p.type))
                    failAt(path, lineNo, "unknown list types '" + ct + " " + vt + "'");
            } else {
                ss >> p.name;
                if (!plyType(t, p.type)) failAt(path, lineNo, "unknown property type '" + t + "'");
            }
            elements.back().properties.push_back(p);
        }
    }
    if (format < 0) failAt(path, 2, "missing the 'format' line");
    size_t dataStart = endHeader + std::strlen("end_header");
    while (dataStart < in.size() && in.data()[dataStart] != '\n') ++dataStart;
    ++dataStart;

    Mesh m;
    PlySource src(in, dataStart, format, path);
    src.mLine = lineNo + 2;
    std::vector<uint32_t> poly;
    for (const PlyElement& e : elements) {
        const bool isVertex = e.name == "vertex", isFace = e.name == "face";
        int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, ia = -1, iface = -1, inx = -1, iny = -1, inz = -1;
        for (size_t k = 0; k < e.properties.size(); ++k) {
            const std::string& n = e.properties[k].name;
            if (n == "x") ix = int(k);
            else if (n == "y") iy = int(k);
            else if (n == "z") iz = int(k);
            else if (n == "red" || n == "r") ir = int(k);
            else if (n == "green" || n == "g") ig = int(k);
            else if (n == "blue" || n == "b") ib = int(k);
            else if (n == "alpha" || n == "a") ia = int(k);
            else if (n == "nx") inx = int(k);
            else if (n == "ny") iny = int(k);
            else if (n == "nz") inz = int(k);
            else if ((n == "vertex_indices" || n == "vertex_index") && e.properties[k].isList) iface = int(k);
        }
        if (isVertex && (ix < 0 || iy < 0 || iz < 0)) failAt(path, 1, "the vertex element lacks x, y or z");
        if (isFace && iface < 0) failAt(path, 1, "the face element has no 'vertex_indices' (or 'vertex_index') list");
        // Every value takes at least a byte: a count the rest of the file
        // cannot hold is damage, found before looping over it.
        if (e.properties.empty()) continue;
        if (double(e.count) * double(e.properties.size()) > double(src.remaining()))
            src.fail(detail::concat("element '", e.name, "' declares ", e.count, " items of ", e.properties.size(),
                                    " values, more than the ", src.remaining(), " bytes left in the file"));
        const bool colours = isVertex && ir >= 0 && ig >= 0 && ib >= 0;
        const bool normals = isVertex && inx >= 0 && iny >= 0 && inz >= 0 && inx < 32 && iny < 32 && inz < 32;
        const uint64_t vertexCount = m.positions.size();
        double values[32];
        for (uint64_t i = 0; i < e.count; ++i) {
            poly.clear();
            for (size_t k = 0; k < e.properties.size(); ++k) {
                const PlyProperty& p = e.properties[k];
                if (!p.isList) {
                    const double v = src.read(p.type);
                    if (k < 32) values[k] = v;
                    continue;
                }
                const double nItems = src.read(p.countType);
                if (nItems < 0 || nItems > 1e6) src.fail(detail::concat("list length ", nItems, " is not plausible"));
                for (int j = 0; j < int(nItems); ++j) {
                    const double v = src.read(p.type);
                    if (int(k) == iface) {
                        if (v < 0 || v >= double(vertexCount))
                            src.fail(
                                detail::concat("vertex index ", v, " is out of range 0..", int64_t(vertexCount) - 1));
                        poly.push_back(uint32_t(v));
                    }
                }
            }
            if (isVertex) {
                const DVec3 p(values[ix], values[iy], values[iz]);
                if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                    src.fail("vertex coordinate is not finite");
                m.positions.push_back(p);
                if (normals) {
                    const Vec3 nv(static_cast<float>(values[inx]), static_cast<float>(values[iny]),
                                  static_cast<float>(values[inz]));
                    if (!std::isfinite(nv.x) || !std::isfinite(nv.y) || !std::isfinite(nv.z))
                        src.fail(detail::concat("the normal of vertex ", m.positions.size() - 1, " is not finite"));
                    m.normals.push_back(nv);
                }
                if (colours) {
                    const bool floats = e.properties[size_t(ir)].type == PlyType::Float32 ||
                                        e.properties[size_t(ir)].type == PlyType::Float64;
                    const double s = floats ? 255.0 : 1.0;
                    auto ch = [&](int idx, double dflt) {
                        return uint8_t(std::clamp(idx >= 0 ? values[idx] * s : dflt, 0.0, 255.0));
                    };
                    Rgba8 c(ch(ir, 0), ch(ig, 0), ch(ib, 0), ch(ia, 255));
                    if (c.isEmpty()) c = Rgba8(c.r(), c.g(), c.b(), 1);
                    m.vertexColours.push_back(c);
                }
            } else if (isFace) {
                if (poly.size() < 3) src.fail(detail::concat("a face needs at least 3 vertices, got ", poly.size()));
                addPolygon(m, poly, -1);
            }
        }
    }
    return m;
}

/// Point clouds as text: .xyz lines "x y z [nx ny nz [r g b]]" (normals
/// when 6 or 9 numbers, colours 0..255 when 9); .pts (Leica) an optional
/// first line with the count, then "x y z [intensity [r g b]]".  Every line
/// of a file has the same number of values.
Mesh loadPointText(const std::string& path, bool pts)
{
    std::ifstream in(path);
    if (!in) throw FileError(path + ": cannot open for reading");
    Mesh m;
    std::string line;
    size_t lineNo = 0, columns = 0;
    std::vector<double> v;
    while (std::getline(in, line)) {
        ++lineNo;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream ss(line);
        v.clear();
        std::string token;
        while (ss >> token) {
            const size_t i = v.size();
            v.push_back(parseNumber(token, path, lineNo,
                                    i < 3                ? "a coordinate"
                                    : !pts && i < 6      ? "a normal component"
                                    : i >= (pts ? 4 : 6) ? "a colour component"
                                                         : "the intensity"));
        }
        if (v.empty()) continue;
        if (pts && m.positions.empty() && columns == 0 && v.size() == 1) continue; // the point count
        if (columns == 0) {
            columns = v.size();
            const bool ok =
                pts ? (columns == 3 || columns == 4 || columns == 7) : (columns == 3 || columns == 6 || columns == 9);
            if (!ok)
                failAt(path, lineNo,
                       detail::concat("expected ",
                                      pts ? "3, 4 or 7 values (x y z [intensity [r g b]])"
                                          : "3, 6 or 9 values (x y z [nx ny nz [r g b]])",
                                      ", got ", columns));
        } else if (v.size() != columns) {
            failAt(path, lineNo, detail::concat("expected ", columns, " values like the lines before, got ", v.size()));
        }
        for (int a = 0; a < 3; ++a)
            if (!std::isfinite(v[size_t(a)])) failAt(path, lineNo, "point coordinate is not finite");
        m.positions.emplace_back(v[0], v[1], v[2]);
        const bool normals = !pts && columns >= 6;
        if (normals) {
            if (!std::isfinite(v[3]) || !std::isfinite(v[4]) || !std::isfinite(v[5]))
                failAt(path, lineNo, "the normal is not finite");
            m.normals.emplace_back(float(v[3]), float(v[4]), float(v[5]));
        }
        const size_t rgb = pts ? 4 : 6;
        if (columns >= rgb + 3) {
            auto ch = [&](double c) { return uint8_t(std::clamp(c, 0.0, 255.0)); };
            m.vertexColours.emplace_back(ch(v[rgb]), ch(v[rgb + 1]), ch(v[rgb + 2]), uint8_t(255));
        }
        if (m.positions.size() > (size_t(1) << 31)) failAt(path, lineNo, "more than 2^31 points");
    }
    return m;
}

} // namespace

bool isMeshFile(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    return ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl" || ext == ".xyz" || ext == ".pts";
}

Rgba8 Texture::sample(double u, double v) const
{
    if (width <= 0 || height <= 0 || texels.empty()) return kDefaultMeshColour;
    if (!std::isfinite(u) || !std::isfinite(v)) u = v = 0.0;
    // Texel centres at (i + 0.5) / width; rows counted from the bottom (OBJ).
    const double x = (u - std::floor(u)) * width - 0.5, y = (1.0 - (v - std::floor(v))) * height - 0.5;
    const double fx = std::floor(x), fy = std::floor(y);
    const double tx = x - fx, ty = y - fy;
    auto at = [&](int64_t i, int64_t j) {
        i = ((i % width) + width) % width;
        j = ((j % height) + height) % height;
        return texels[size_t(j) * size_t(width) + size_t(i)];
    };
    const int64_t i0 = int64_t(fx), j0 = int64_t(fy);
    const Rgba8 a = at(i0, j0), b = at(i0 + 1, j0), c = at(i0, j0 + 1), d = at(i0 + 1, j0 + 1);
    auto mix = [&](uint8_t p, uint8_t q, uint8_t r, uint8_t s2) {
        const double top = p + (q - p) * tx, bottom = r + (s2 - r) * tx;
        return uint8_t(std::lround(top + (bottom - top) * ty));
    };
    return Rgba8(mix(a.r(), b.r(), c.r(), d.r()), mix(a.g(), b.g(), c.g(), d.g()), mix(a.b(), b.b(), c.b(), d.b()),
                 mix(a.a(), b.a(), c.a(), d.a()));
}

Mesh loadMesh(const std::string& path)
{
    std::error_code ec;
    if (!fs::exists(path, ec)) throw FileError(path + ": no such file", FileError::Kind::NotFound);
    const std::string ext = lowerExtension(path);
    Mesh m;
    if (ext == ".obj") m = loadObj(path);
    else if (ext == ".ply") m = loadPly(path);
    else if (ext == ".off") m = loadOff(path);
    else if (ext == ".stl") m = loadStl(path);
    else if (ext == ".xyz" || ext == ".pts") m = loadPointText(path, ext == ".pts");
    else throw Error(path + ": not a mesh format vdbvox reads (.obj, .ply, .off, .stl, .xyz, .pts)");
    // Vertices without faces are a point cloud; faces that were all
    // degenerate are not (the file meant a surface).
    if (m.triangles.empty() && (m.positions.empty() || m.skippedTriangles))
        throw Error(path + ": the mesh has no triangles and no points" +
                    (m.skippedTriangles ? detail::concat(" (", m.skippedTriangles, " degenerate faces were skipped)")
                                        : std::string()));
    if (m.triangles.empty() && !m.vertexColours.empty() && m.vertexColours.size() != m.positions.size())
        m.vertexColours.clear();
    if (m.triangleMaterial.size() != m.triangles.size()) m.triangleMaterial.assign(m.triangles.size(), -1);
    return m;
}

} // namespace vdbvox
