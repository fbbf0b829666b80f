// views/brick_march.h — a two-level DDA over a table of 8^3 cubes and their
// occupancy bricks, for walks that stop at the first span.
//
// Runs on: host and device.  marchCells() (cell_march.h) finds every cell by
// a descent and steps across it with an exit-face computation and a search for
// the voxel on the other axes — costly work for every step, and near a
// surface most steps are short.  Once a view has flattened its structure into
// a dense table of 8^3 cubes (each either a 512-bit occupancy brick, or a
// uniform or empty cell of known size), a first-hit or shadow ray can instead
// run two incremental DDAs (Amanatides & Woo 1987) nested the way two-level
// grids are walked: one cube per step through empty cubes, one voxel per step
// (a bit test) inside bricks.  Larger empty or uniform cells still take one
// cell step.
//
// The voxels, their order, the crossing times and the entered axes are the
// dense view's bit for bit: every crossing is faceCrossing() of its face (the
// cube DDA's faces are a subset of the voxel DDA's, compared with the same
// lowest-axis tie rule), and the voxel a ray occupies on entering a brick is
// found with the same search marchCells() uses.
//
// Grid concept:
//   int32_t origin[3];   voxel at the corner of cube (0,0,0); cubes are 8^3
//   int32_t dims[3];     cubes per axis (dims[0] fastest); the table covers
//                        the active box
//   int32_t cellOrigin[3];  cells of size s start at cellOrigin + k * s
//   uint8_t kind(int64_t cube) const;   kBrickCube, or log2 of the cell's size (>= 3)
//   uint32_t value(int64_t cube) const; the brick's id, or the cell's colour (0: empty)
//   bool occupied(uint32_t brick, const int32_t rel[3]) const;  rel: voxel - cube corner
//   uint32_t colour(uint32_t brick, const int32_t rel[3]) const;
// and, for the CPU renderer's SIMD packets (render/src/packet_march.h), the
// arrays behind them: kinds() and values() (kind(i) == kinds()[i]), and where
// the occupancy is a bit mask, brickWords(brick): 8 words, word z holding
// bit x + 8y.

#pragma once

#include "vdbvox/base/ray.h"
#include "vdbvox/views/brick_band.h"
#include "vdbvox/views/cell_march.h"
#include "vdbvox/views/span.h"

#include <cfloat>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace vdbvox {

/// Cube edge of a brick grid: 2^3 voxels.
constexpr int kBrickLog2 = 3;
/// Kind of a cube that holds a brick (the high bit; the other kinds are log2 sizes).
constexpr uint8_t kBrickCube = 0x80;
/// Empty cells from 64^3 up are crossed in one cell step; smaller ones cube by
/// cube.  A cube step is a few increments, a cell step an exit-face search and
/// a voxel search: walking 16^3 and 32^3 cells as cubes was the faster choice
/// when measured (docs/ARCHITECTURE.md, "Render acceleration").
constexpr int kCellStepLog2 = 6;

/// After a cube-DDA step the voxel is known on the entered axis only: the
/// voxel on the others, as the voxel DDA would be there, for a ray that
/// enters the cube at `corner` at t (a brick or a cell begins there).
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE void voxelOnEnteringCube(const BoxedRay& r, float t, int enteredAxis,
                                                           const int32_t corner[3], int32_t p[3])
{
    constexpr int32_t kSide = int32_t(1) << kBrickLog2;
    for (int a = 0; a < 3; ++a)
        if (a != enteredAxis && r.d[a] != 0.0f)
            p[a] = voxelAtCrossing(r.o[a], r.d[a], r.inv[a], t, a < enteredAxis, corner[a], corner[a] + kSide - 1);
}

/// One cell step across the cell of log2 size `kind` holding voxel p (a
/// uniform cell of `colour`, or an empty one, 0), exactly as marchCells()
/// takes it: its span is visited, then p, t and enteredAxis move to the voxel
/// across its exit face.  False where the walk ends there (the visitor
/// stopped it, or the ray leaves the range or the active box).
template <class Grid, class Visitor>
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE bool crossBrickGridCell(const BoxedRay& r, const Grid& grid, uint8_t kind,
                                                          uint32_t colour, float tEnd, int32_t p[3], float& t,
                                                          int8_t& enteredAxis, Visitor& visit)
{
    const int32_t size = int32_t(1) << kind;
    int32_t cell[3];
    for (int a = 0; a < 3; ++a) cell[a] = ((p[a] - grid.cellOrigin[a]) & ~(size - 1)) + grid.cellOrigin[a];
    int exitAxis = 0;
    const float tExit = cellExit(r, cell, size, exitAxis);
    const float t1 = tExit < tEnd ? tExit : tEnd;
    if ((colour & 0xffu) != 0u && t1 >= t) {
        Span s{t, t1, Rgba8(colour), enteredAxis, Coord(p[0], p[1], p[2])};
        if (!visit(s)) return false;
    }
    if (tExit >= tEnd) return false;
    int32_t q[3];
    neighbourVoxel(r, cell, size, p, tExit, exitAxis, q);
    if (q[exitAxis] < r.amin[exitAxis] || q[exitAxis] > r.amax[exitAxis]) return false;
    for (int a = 0; a < 3; ++a) p[a] = q[a];
    t = tExit;
    enteredAxis = int8_t(exitAxis);
    return true;
}

/// Whether a visitor carries brick bands (brick_band.h): a pointer `bands`,
/// per brick id of the grid it walks, or null.
template <class Visitor, class = void>
struct HasBrickBands : std::false_type {};
template <class Visitor>
struct HasBrickBands<Visitor, std::void_t<decltype(std::declval<const Visitor&>().bands)>> : std::true_type {};

/// The voxel DDA's state once it has crossed every face it meets by tb, for
/// a ray in voxel p at t of the brick at `corner` (tb before the brick's
/// exit and the walk's end): on each axis the voxel past the faces crossed
/// by tb (voxelAtCrossing, ties crossed), entered at the latest of those
/// crossings through its axis (the highest axis on ties: the DDA crosses
/// tied faces lowest axis first).  Unmoved when no face is crossed.  False
/// where the DDA would have left the active box on the way (the walk ends,
/// having met nothing: every voxel before tb lies before the band).
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE bool skipToBand(const BoxedRay& r, const int32_t corner[3], float tb, int32_t p[3],
                                                  float& t, int8_t& enteredAxis, float voxelExit[3])
{
    constexpr int32_t kLast = (int32_t(1) << kBrickLog2) - 1;
    int32_t q[3];
    float tEntry = -FLT_MAX;
    int axis = -1;
    for (int a = 0; a < 3; ++a) {
        q[a] = p[a];
        if (r.d[a] == 0.0f) continue;
        const bool up = r.d[a] > 0.0f;
        q[a] =
            voxelAtCrossing(r.o[a], r.d[a], r.inv[a], tb, true, up ? p[a] : corner[a], up ? corner[a] + kLast : p[a]);
        if (q[a] == p[a]) continue;
        const float near = faceCrossing(float(up ? q[a] : q[a] + 1), r.o[a], r.inv[a]);
        if (near >= tEntry) {
            tEntry = near;
            axis = a;
        }
    }
    if (axis < 0) return true;
    for (int a = 0; a < 3; ++a)
        if (q[a] < r.amin[a] || q[a] > r.amax[a]) return false;
    for (int a = 0; a < 3; ++a) {
        p[a] = q[a];
        if (r.d[a] != 0.0f) voxelExit[a] = faceCrossing(float(r.d[a] > 0.0f ? q[a] + 1 : q[a]), r.o[a], r.inv[a]);
    }
    t = tEntry;
    enteredAxis = int8_t(axis);
    return true;
}

template <class Grid, class Visitor>
VDBVOX_HOSTDEV uint32_t marchBrickGrid(const Ray& ray, const CoordBBox& active, const Grid& grid, Visitor& visit,
                                       uint32_t maxSteps)
{
    static_assert(StopsAtFirstSpan<Visitor>::value, "a brick grid reports voxels of uniform cells one by one");
    BoxedRay r;
    if (!r.clip(ray, active)) return 0;
    float t = r.t;
    const float tEnd = r.tEnd;
    int32_t step[3];
    for (int a = 0; a < 3; ++a) step[a] = r.d[a] > 0.0f ? 1 : (r.d[a] < 0.0f ? -1 : 0);
    constexpr int32_t kSide = int32_t(1) << kBrickLog2;

    int32_t p[3] = {r.p[0], r.p[1], r.p[2]}; // the voxel the ray is in (on every axis when voxelKnown)
    int8_t enteredAxis = r.enteredAxis;
    int32_t cube[3];    // its cube, in table coordinates
    float cubeExit[3];  // crossing of the cube's exit face on each axis
    float voxelExit[3]; // crossing of the voxel's exit face on each axis (when voxelKnown)
    bool voxelKnown = true;
    // The crossings of the cube or voxel face ahead of index c on axis a.
    auto cubeFace = [&](int a, int32_t c) {
        return r.d[a] == 0.0f
                   ? FLT_MAX
                   : faceCrossing(float(grid.origin[a] + (c + (step[a] > 0 ? 1 : 0)) * kSide), r.o[a], r.inv[a]);
    };
    auto voxelFace = [&](int a, int32_t v) {
        return r.d[a] == 0.0f ? FLT_MAX : faceCrossing(float(step[a] > 0 ? v + 1 : v), r.o[a], r.inv[a]);
    };
    auto enterCubeOf = [&]() {
        for (int a = 0; a < 3; ++a) {
            cube[a] = (p[a] - grid.origin[a]) >> kBrickLog2;
            cubeExit[a] = cubeFace(a, cube[a]);
            voxelExit[a] = voxelFace(a, p[a]);
        }
    };
    enterCubeOf();

    uint32_t steps = 0;
    while (steps < maxSteps) {
        ++steps;
        if (cube[0] < 0 || cube[1] < 0 || cube[2] < 0 || cube[0] >= grid.dims[0] || cube[1] >= grid.dims[1] ||
            cube[2] >= grid.dims[2])
            return steps; // outside the table (it covers the active box: only by rounding at its faces)
        const int64_t index = (int64_t(cube[2]) * grid.dims[1] + cube[1]) * grid.dims[0] + cube[0];
        const uint8_t kind = grid.kind(index);
        int32_t corner[3];
        for (int a = 0; a < 3; ++a) corner[a] = grid.origin[a] + cube[a] * kSide;
        const bool cellStep = kind != kBrickCube && kind >= kCellStepLog2;
        if (!voxelKnown && (kind == kBrickCube || cellStep || grid.value(index) != 0u)) {
            // Entered through a face of `enteredAxis` by the cube DDA.
            voxelOnEnteringCube(r, t, enteredAxis, corner, p);
            for (int a = 0; a < 3; ++a) voxelExit[a] = voxelFace(a, p[a]);
            voxelKnown = true;
        }
        bool crossAsEmpty = false; // a brick the walk's band shows it passes
        if (kind == kBrickCube) {
            // The voxel DDA through the brick, one bit test per voxel.
            const uint32_t brick = grid.value(index);
            float bandEnd = FLT_MAX;
            if constexpr (HasBrickBands<Visitor>::value) {
                // A contour walk meets the brick's voxels only inside its band
                // (brick_band.h): past the brick if the ray misses the band
                // there, else from where it enters the band to where it leaves.
                if (visit.bands && visit.bands[brick].enabled()) {
                    int a = 0;
                    if (cubeExit[1] < cubeExit[a]) a = 1;
                    if (cubeExit[2] < cubeExit[a]) a = 2;
                    float tb0 = 0.0f, tb1 = 0.0f;
                    if (!bandInterval(visit.bands[brick], corner, r.o, r.d, tEnd, tb0, tb1) || tb1 < t ||
                        tb0 >= cubeExit[a] || tb0 >= tEnd) {
                        crossAsEmpty = true;
                    } else {
                        if (tb0 > t && !skipToBand(r, corner, tb0, p, t, enteredAxis, voxelExit)) return steps;
                        bandEnd = tb1;
                    }
                }
            }
            while (!crossAsEmpty) {
                if (t > bandEnd) {
                    crossAsEmpty = true; // past the band: nothing more to take here
                    break;
                }
                const int32_t rel[3] = {p[0] - corner[0], p[1] - corner[1], p[2] - corner[2]};
                int a = 0;
                if (voxelExit[1] < voxelExit[a]) a = 1;
                if (voxelExit[2] < voxelExit[a]) a = 2;
                const float tNext = voxelExit[a];
                if (grid.occupied(brick, rel)) {
                    const float t1 = tNext < tEnd ? tNext : tEnd;
                    if (t1 >= t) {
                        Span s{t, t1, Rgba8(grid.colour(brick, rel)), enteredAxis, Coord(p[0], p[1], p[2])};
                        if (!visit(s)) return steps;
                    }
                }
                if (tNext >= tEnd) return steps;
                t = tNext;
                p[a] += step[a];
                enteredAxis = int8_t(a);
                if (p[a] < r.amin[a] || p[a] > r.amax[a]) return steps;
                voxelExit[a] = voxelFace(a, p[a]);
                if (p[a] < corner[a] || p[a] >= corner[a] + kSide) {
                    // Into the next cube, the voxel state still exact.
                    cube[a] += step[a];
                    cubeExit[a] = cubeFace(a, cube[a]);
                    break;
                }
                if (steps >= maxSteps) return steps;
                ++steps;
            }
            if (!crossAsEmpty) continue;
        } else {
            const uint32_t colour = grid.value(index);
            if (cellStep || colour != 0u) {
                // A uniform cell, or an empty one larger than the cube: one cell step.
                if (!crossBrickGridCell(r, grid, kind, colour, tEnd, p, t, enteredAxis, visit)) return steps;
                enterCubeOf();
                continue;
            }
        }
        // An empty cube (or a brick crossed as one): one step of the cube DDA.
        int a = 0;
        if (cubeExit[1] < cubeExit[a]) a = 1;
        if (cubeExit[2] < cubeExit[a]) a = 2;
        const float tNext = cubeExit[a];
        if (tNext >= tEnd) return steps;
        t = tNext;
        cube[a] += step[a];
        enteredAxis = int8_t(a);
        p[a] = grid.origin[a] + cube[a] * kSide + (step[a] > 0 ? 0 : kSide - 1);
        if (p[a] < r.amin[a] || p[a] > r.amax[a]) return steps;
        cubeExit[a] = cubeFace(a, cube[a]);
        voxelKnown = false;
    }
    return steps;
}

} // namespace vdbvox
