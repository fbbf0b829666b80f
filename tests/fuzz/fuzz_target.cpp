// fuzz_target.cpp — one libFuzzer entry point per loader vdbvox owns: OBJ,
// MTL, PLY, OFF, STL, .mxo, .svdag, .vxd (the raw dense header and payload), .binvox,
// .vox and the CSG scene file — and .vdb, OpenVDB's reader behind our
// containment (only that target links the OpenVDB backend).  The build compiles this file once per target
// with VDBVOX_FUZZ_TARGET set to its name (tests/fuzz/CMakeLists.txt).
//
// Runs on: host, single input at a time.  Each input is written to a
// temporary file (the loaders read files, as users give them) and loaded;
// whatever loads is then used — counted, bounded, voxelized or rendered — so
// a loader that accepts a structure its users cannot handle is found too.
// A vdbvox::Error is the correct answer to a bad file; anything else (a
// crash, a sanitizer report, another exception, a hang) is a finding.
#include "vdbvox/base/binary_io.h"
#include "vdbvox/render/cpu_renderer.h"
#include "vdbvox/volume/dense_volume.h"
#include "vdbvox/base/error.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/dag/dag_volume.h"
#include "vdbvox/octree/octree_volume.h"
#if defined(VDBVOX_FUZZ_VDB)
#include "vdbvox/vdb/vdb_volume.h"
#endif
#include "vdbvox/volume/registry.h"
#include "vdbvox/mesh/voxelizer.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/render/framing.h"
#include "vdbvox/procedural/palette.h"
#include "vdbvox/procedural/scene_file.h"
#include "vdbvox/procedural/generate.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <unistd.h>

#ifndef VDBVOX_FUZZ_TARGET
#error "compile with -DVDBVOX_FUZZ_TARGET=\"obj\" (or another target name)"
#endif

namespace {

using namespace vdbvox;

const std::string kTarget = VDBVOX_FUZZ_TARGET;

/// A per-process scratch folder for the input files.
const std::filesystem::path& scratch()
{
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() / ("vdbvox-fuzz-" + kTarget + "-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

std::string writeInput(const std::string& name, const uint8_t* data, size_t size)
{
    const std::string path = (scratch() / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path;
}

/// Uses a loaded volume the way the tool does: counts, bounds, a tiny render.
void exercise(const Volume& v)
{
    const uint64_t count = v.activeVoxelCount();
    const CoordBBox b = v.bounds();
    uint64_t seen = 0;
    v.forEachActive([&](const Coord& c, Rgba8) {
        if (!v.extent().contains(c)) std::abort(); // a voxel outside its own extent
        ++seen;
    });
    if (seen != count) std::abort();
    if (count > 0 && b.empty()) std::abort();
    RenderSettings s;
    s.camera = autoFrameCamera(v.worldBounds(), 16, 12);
    s.lights = {autoLight(v.worldBounds(), s.camera)};
    s.threads = 1;
    CpuRenderer().render(v.view(), v.transform(), s);
}

void exercise(const Mesh& m)
{
    if (m.triangles.empty() || m.triangles.size() > 20000) return;
    for (const auto& t : m.triangles)
        for (uint32_t i : t)
            if (i >= m.positions.size()) std::abort(); // an index the reader should have refused
    const GridPlacement grid = placeGrid(m, 16);
    voxelizeSurface(m, grid, nullptr, 1);
}

/// Our formats carry checksums, so almost every mutation would stop at the
/// checksum test.  For inputs of even length the fuzzer's bytes get valid
/// checksums (header and payload) before loading, so the structural checks
/// behind them are fuzzed too; odd lengths exercise the checksum refusals.
std::vector<uint8_t> withValidChecksums(const uint8_t* data, size_t size)
{
    std::vector<uint8_t> b(data, data + size);
    if (size % 2 != 0) return b;
    auto put = [&](size_t at, uint64_t v) { std::memcpy(b.data() + at, &v, 8); };
    if (kTarget == "mxo" && size >= 80) {
        put(56, uint64_t(size - 80)); // payload size = what follows the header
        put(64, checksum64(b.data() + 80, size - 80));
        put(72, checksum64(b.data(), 72));
    } else if (kTarget == "svdag" && size >= 104) {
        put(80, uint64_t(size - 104)); // payload size = what follows the header
        put(88, checksum64(b.data() + 104, size - 104));
        put(96, checksum64(b.data(), 96));
    } else if (kTarget == "vxd" && size >= 104) {
        put(88, checksum64(b.data() + 104, size - 104));
        put(96, checksum64(b.data(), 96));
    }
    return b;
}

void runOne(const uint8_t* raw, size_t rawSize)
{
    const std::vector<uint8_t> fixed = withValidChecksums(raw, rawSize);
    const uint8_t* data = fixed.data();
    const size_t size = fixed.size();
    if (kTarget == "scene") {
        const Scene scene =
            parseSceneText(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json", Colouring());
        DenseVolume v(CoordBBox::fromDim(16, 16, 16), Transform(2.0 / 16, DVec3(-1.0)));
        generateInto(v, *scene.root, 1);
        exercise(v);
    } else if (kTarget == "mtl") {
        writeInput("fuzz.mtl", data, size);
        const char obj[] = "mtllib fuzz.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl b\nf 3 2 1\n";
        exercise(loadMesh(writeInput("fuzz.obj", reinterpret_cast<const uint8_t*>(obj), sizeof obj - 1)));
    } else if (kTarget == "obj" || kTarget == "ply" || kTarget == "off" || kTarget == "stl") {
        exercise(loadMesh(writeInput("fuzz." + kTarget, data, size)));
    } else {
        // Volume formats, each through the registry as `vdbvox info` opens them.
        exercise(*BackendRegistry::global().open(writeInput("fuzz." + kTarget, data, size)));
    }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    registerOctreeBackend(BackendRegistry::global()); // .mxo, and the storage of .binvox/.vox
    registerDagBackend(BackendRegistry::global());
#if defined(VDBVOX_FUZZ_VDB)
    registerVdbBackend(BackendRegistry::global());
#endif
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    try {
        runOne(data, size);
    } catch (const vdbvox::Error&) {
        // Refused with a sentence: what a bad file must get.
    }
    return 0;
}
