// binvox.cpp — .binvox reading and writing (host).
#include "vdbvox/formats/binvox.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/memory_budget.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

namespace vdbvox {

bool isBinvoxFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    char magic[7] = {};
    return in.read(magic, 7) && std::memcmp(magic, "#binvox", 7) == 0;
}

std::unique_ptr<Volume> readBinvox(const std::string& path, const BackendEntry& backend)
{
    BinaryReader in(path);
    const uint8_t* d = in.data();
    const size_t n = in.size();
    size_t pos = 0, line = 0;
    auto nextLine = [&]() {
        if (pos >= n) in.fail(pos, "file ends inside the header (expected a 'data' line)");
        const size_t start = pos;
        while (pos < n && d[pos] != '\n') ++pos;
        std::string s(reinterpret_cast<const char*>(d) + start, pos - start);
        if (pos < n) ++pos;
        ++line;
        if (!s.empty() && s.back() == '\r') s.pop_back();
        return s;
    };
    auto fail = [&](const std::string& msg) { throw Error(detail::concat(path, ":", line, ": ", msg)); };
    if (nextLine() != "#binvox 1") fail("expected '#binvox 1' as the first line");
    int dim[3] = {0, 0, 0};
    double translate[3] = {0, 0, 0}, scale = 1.0;
    bool haveDim = false;
    size_t dimLine = 0;
    while (true) {
        const std::string s = nextLine();
        std::istringstream ss(s);
        std::string key;
        ss >> key;
        if (key == "data") break;
        if (!key.empty() && key[0] == '#') continue; // comments are allowed in the header
        if (key == "dim") {
            if (!(ss >> dim[0] >> dim[1] >> dim[2])) fail("expected 'dim D D D'");
            haveDim = true;
            dimLine = line;
        } else if (key == "translate") {
            if (!(ss >> translate[0] >> translate[1] >> translate[2])) fail("expected 'translate x y z'");
            for (double t : translate)
                if (!std::isfinite(t)) fail("translate is not finite");
        } else if (key == "scale") {
            if (!(ss >> scale)) fail("expected 'scale s'");
            if (!(scale > 0.0) || !std::isfinite(scale)) fail(detail::concat("scale ", scale, " is not positive"));
        } else if (!key.empty()) {
            fail("unknown header line '" + s + "'");
        }
    }
    if (!haveDim) fail("no 'dim' line before 'data'");
    line = dimLine; // the checks below are about the dim line
    if (dim[0] != dim[1] || dim[1] != dim[2])
        fail(detail::concat("dim ", dim[0], " ", dim[1], " ", dim[2], " is not a cube, which binvox grids are"));
    const int D = dim[0];
    if (D < 1 || D > kBinvoxMaxDim) fail(detail::concat("dim ", D, " is outside 1..", kBinvoxMaxDim));

    const uint64_t total = uint64_t(D) * uint64_t(D) * uint64_t(D);
    // Pass 1 checks every run and counts the occupied voxels without
    // allocating: two bytes of runs can describe 255 voxels, so the budget is
    // checked against the count before pass 2 stages them.
    const size_t dataStart = pos;
    uint64_t index = 0, occupied = 0;
    while (pos + 1 < n && index < total) {
        const uint8_t value = d[pos], count = d[pos + 1];
        if (value > 1) in.fail(pos, detail::concat("run value ", int(value), " is not 0 or 1"));
        if (count == 0) in.fail(pos + 1, "run count 0 (counts are 1..255)");
        if (index + count > total)
            in.fail(pos + 1, detail::concat("runs cover more than the ", total, " voxels of a ", D, "^3 grid"));
        occupied += value ? count : 0;
        index += count;
        pos += 2;
    }
    if (index != total)
        in.fail(pos, detail::concat("runs cover ", index, " of the ", total, " voxels of a ", D,
                                    "^3 grid (file truncated?)"));
    if (pos != n) in.fail(pos, detail::concat(n - pos, " bytes after the last run"));
    const CoordBBox extent = CoordBBox::fromDim(D, D, D);
    MemoryBudget::process().require(occupied * sizeof(VoxelRecord) + backend.estimateBytes(extent, occupied),
                                    detail::concat(path, ": its ", occupied, " occupied voxels"));

    std::vector<VoxelRecord> voxels;
    voxels.reserve(size_t(occupied));
    index = 0;
    for (pos = dataStart; index < total; pos += 2) {
        const uint8_t value = d[pos], count = d[pos + 1];
        if (value) {
            for (uint64_t i = index; i < index + count; ++i) {
                // y fastest, then z, then x.
                const int32_t y = int32_t(i % uint64_t(D)), z = int32_t((i / uint64_t(D)) % uint64_t(D)),
                              x = int32_t(i / (uint64_t(D) * uint64_t(D)));
                voxels.push_back({Coord(x, y, z), kBinvoxColour});
            }
        }
        index += count;
    }

    const Transform xform(scale / D, DVec3(translate[0], translate[1], translate[2]));
    auto vol = backend.create(extent, xform);
    vol->insertBatch(voxels.data(), voxels.size());
    return vol;
}

void writeBinvox(const Volume& volume, const std::string& path)
{
    const CoordBBox e = volume.extent();
    const int64_t D = std::max({e.dim(0), e.dim(1), e.dim(2)});
    VDBVOX_CHECK(D >= 1 && D <= kBinvoxMaxDim, path, ": a binvox grid of ", D, "^3 exceeds the limit of ",
                 kBinvoxMaxDim, "^3; convert a smaller volume");
    // The dense occupancy, and runs of at most two bytes per voxel.
    MemoryBudget::process().require(uint64_t(D * D * D) * 3, detail::concat(path, ": writing a ", D, "^3 binvox grid"));
    std::vector<uint8_t> occupied(size_t(D * D * D), 0);
    volume.forEachActive([&](const Coord& c, Rgba8) {
        const int64_t x = c.x - e.min.x, y = c.y - e.min.y, z = c.z - e.min.z;
        occupied[size_t((x * D + z) * D + y)] = 1; // y fastest, then z, then x
    });
    const Transform& t = volume.transform();
    const DVec3 origin = t.indexToWorld(DVec3(e.min.x, e.min.y, e.min.z));
    std::ostringstream header;
    header.precision(17);
    header << "#binvox 1\ndim " << D << ' ' << D << ' ' << D << "\ntranslate " << origin.x << ' ' << origin.y << ' '
           << origin.z << "\nscale " << t.voxelSize() * double(D) << "\ndata\n";
    std::vector<uint8_t> runs;
    for (size_t i = 0; i < occupied.size();) {
        const uint8_t v = occupied[i];
        size_t j = i;
        while (j < occupied.size() && occupied[j] == v && j - i < 255) ++j;
        runs.push_back(v);
        runs.push_back(uint8_t(j - i));
        i = j;
    }
    const std::string h = header.str();
    AtomicFileWriter out(path);
    out.write(h.data(), h.size());
    out.write(runs.data(), runs.size());
    out.commit();
}

void registerBinvoxFormat(BackendRegistry& registry)
{
    // Reading and writing stage one byte of occupancy per voxel of the cube.
    registry.add(fileFormatEntry("binvox",
                                 "binvox occupancy grids (read into the octree backend, written from any volume)",
                                 ".binvox", &isBinvoxFile, &readBinvox, &writeBinvox, "octree",
                                 [](const CoordBBox& extent) { return uint64_t(extent.volume()); }));
}

} // namespace vdbvox
