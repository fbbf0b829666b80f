// views/cell_march.h — the hierarchical ray walk shared by every sparse view.
//
// Runs on: host and device.  A view supplies a Walker that names the uniform
// cell (a power-of-two cube) containing a voxel:
//     uint32_t cellAt(const int32_t p[3], int& log2Size);   // packed colour, 0 = empty
//     int32_t gridOrigin[3];   // cells of size s start at gridOrigin + k * s
// (NanoVDB aligns cells to absolute multiples of their size, origin 0; the
// octree aligns them to its cube's corner.)
// marchCells() reports each non-empty cell as one span (nearest first), skips
// each empty cell in one step, and steps across exit faces with the same
// crossing arithmetic and tie rule as the dense DDA (span.h), so all views
// visit the same voxels bit for bit.
//
// A walker may also stop at a brick (static constexpr bool kBricks = true):
// cellAt() sets `brick` and names the brick's size, and
//     uint32_t brickVoxel(const int32_t rel[3]) const;   // rel = voxel - brick corner
// answers one voxel of it cheaply.  marchCells() then walks the brick voxel by
// voxel with the dense DDA itself — a few instructions per voxel instead of a
// descent per cell — and reports each non-empty voxel as a span.
#pragma once

#include "vdbvox/base/ray.h"
#include "vdbvox/views/span.h"

#include <cfloat>
#include <cstdint>

namespace vdbvox {

/// Where a ray clipped to the active box [amin, amax] starts: the voxel at
/// parameter t (the clip's entry), clamped into the box against rounding at
/// its faces, written to p.  Returns the axis of the face the ray entered
/// through, or -1 when it starts inside the box.
VDBVOX_HOSTDEV inline int8_t boxEntryVoxel(const Ray& ray, const float o[3], const float d[3], const float inv[3],
                                           const int32_t amin[3], const int32_t amax[3], float t, int32_t p[3])
{
    int8_t enteredAxis = -1;
    float bestEntry = -FLT_MAX;
    for (int a = 0; a < 3; ++a) {
        const int32_t v = int32_t(floorf(o[a] + d[a] * t));
        p[a] = v < amin[a] ? amin[a] : (v > amax[a] ? amax[a] : v);
        if (d[a] != 0.0f) {
            const float face = d[a] > 0.0f ? float(amin[a]) : float(amax[a] + 1);
            const float entry = faceCrossing(face, o[a], inv[a]);
            if (entry > bestEntry) {
                bestEntry = entry;
                enteredAxis = int8_t(a);
            }
        }
    }
    return bestEntry < ray.tmin ? int8_t(-1) : enteredAxis;
}

/// The voxel along one axis (origin oa, direction da != 0, inverse ia) that
/// the dense DDA occupies when it crosses a face of another axis at tExit,
/// within [lo, hi]: it has crossed every face of this axis earlier than tExit,
/// and those at tExit exactly when this axis is the lower one (`lowerAxis`:
/// lower axes win ties).  A rounded guess, corrected face by face.
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE int32_t voxelAtCrossing(float oa, float da, float ia, float tExit, bool lowerAxis,
                                                          int32_t lo, int32_t hi)
{
    int32_t g = int32_t(floorf(oa + da * tExit));
    g = g < lo ? lo : (g > hi ? hi : g);
    auto crossed = [&](int32_t face) {
        const float tf = faceCrossing(float(face), oa, ia);
        return tf < tExit || (tf == tExit && lowerAxis);
    };
    if (da > 0.0f) {
        while (g > lo && !crossed(g)) --g;
        while (g < hi && crossed(g + 1)) ++g;
    } else {
        while (g < hi && !crossed(g + 1)) ++g;
        while (g > lo && crossed(g)) --g;
    }
    return g;
}

/// What every march starts from: the ray clipped to the active box, as
/// [t, tEnd); its origin, direction and inverse direction per axis; the box's
/// corners; and the voxel at t (clamped into the box) with the entered axis.
struct BoxedRay {
    float o[3], d[3], inv[3];
    int32_t amin[3], amax[3];
    float t = 0.0f, tEnd = 0.0f;
    int32_t p[3];
    int8_t enteredAxis = -1;

    /// False when the box is empty or the ray misses it.
    VDBVOX_HOSTDEV bool clip(const Ray& ray, const CoordBBox& active)
    {
        if (active.empty()) return false;
        Vec3 lo, hi;
        indexBoxCorners(active, lo, hi);
        if (!clipRayToBox(ray, lo, hi, t, tEnd)) return false;
        for (int a = 0; a < 3; ++a) {
            o[a] = axisOf(ray.origin, a);
            d[a] = axisOf(ray.dir, a);
            inv[a] = d[a] != 0.0f ? 1.0f / d[a] : 0.0f;
            amin[a] = active.min[a];
            amax[a] = active.max[a];
        }
        enteredAxis = boxEntryVoxel(ray, o, d, inv, amin, amax, t, p);
        return true;
    }
};

/// Where the ray leaves the cell [cell, cell + size)^3: the exit time, and
/// in `exitAxis` the axis of the exit face (the lowest axis on ties).
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE float cellExit(const BoxedRay& r, const int32_t cell[3], int32_t size, int& exitAxis)
{
    float tExit = FLT_MAX;
    exitAxis = 0;
    for (int a = 0; a < 3; ++a) {
        if (r.d[a] == 0.0f) continue;
        const float ta = faceCrossing(float(r.d[a] > 0.0f ? cell[a] + size : cell[a]), r.o[a], r.inv[a]);
        if (ta < tExit) {
            tExit = ta;
            exitAxis = a;
        }
    }
    return tExit;
}

/// The voxel q across the exit face of the cell [cell, cell + size)^3 that
/// the ray (in voxel p) leaves at tExit through a face of exitAxis.  On the
/// other axes it is the voxel the DDA would be in when it crosses that face:
/// it has crossed every face of axis a earlier than tExit, and those at tExit
/// exactly when a < exitAxis (lower axes win ties).
VDBVOX_HOSTDEV VDBVOX_FORCEINLINE void neighbourVoxel(const BoxedRay& r, const int32_t cell[3], int32_t size,
                                                      const int32_t p[3], float tExit, int exitAxis, int32_t q[3])
{
    for (int a = 0; a < 3; ++a) {
        if (a == exitAxis) {
            q[a] = r.d[a] > 0.0f ? cell[a] + size : cell[a] - 1;
            continue;
        }
        // A one-voxel cell leaves no choice on the other axes (the common
        // case near surfaces): skip the search.
        q[a] = size > 1 && r.d[a] != 0.0f
                   ? voxelAtCrossing(r.o[a], r.d[a], r.inv[a], tExit, a < exitAxis, cell[a], cell[a] + size - 1)
                   : p[a];
    }
}

template <class Walker, class Visitor>
VDBVOX_HOSTDEV uint32_t marchCells(const Ray& ray, const CoordBBox& active, Walker& walker, Visitor& visit,
                                   uint32_t maxSteps)
{
    BoxedRay r;
    if (!r.clip(ray, active)) return 0;
    const float* o = r.o;
    const float* d = r.d;
    const float* inv = r.inv;
    const int32_t* amin = r.amin;
    const int32_t* amax = r.amax;
    float t = r.t;
    const float tEnd = r.tEnd;
    int32_t p[3] = {r.p[0], r.p[1], r.p[2]};
    int8_t enteredAxis = r.enteredAxis;

    uint32_t steps = 0;
    while (steps < maxSteps) {
        ++steps;
        int log2Size = 0;
        const uint32_t colour = walker.cellAt(p, log2Size);
        // Exit of the cell [cell, cell + size); ties go to the lowest axis.
        const int32_t size = int32_t(1) << log2Size;
        int32_t cell[3];
        for (int a = 0; a < 3; ++a) cell[a] = ((p[a] - walker.gridOrigin[a]) & ~(size - 1)) + walker.gridOrigin[a];
        if constexpr (Walker::kBricks) {
            if (walker.brick) {
                // Voxel DDA through the brick [cell, cell + size)^3 from voxel p
                // at t: the dense view's stepping (DdaState::step1) exactly, so
                // the voxels and their order are the dense view's.
                int32_t c[3] = {p[0], p[1], p[2]};
                float tMax[3];
                for (int a = 0; a < 3; ++a)
                    tMax[a] = d[a] == 0.0f ? FLT_MAX : faceCrossing(float(d[a] > 0.0f ? c[a] + 1 : c[a]), o[a], inv[a]);
                bool done = false;
                while (true) {
                    const int32_t rel[3] = {c[0] - cell[0], c[1] - cell[1], c[2] - cell[2]};
                    const uint32_t v = walker.brickVoxel(rel);
                    int a = 0;
                    if (tMax[1] < tMax[a]) a = 1;
                    if (tMax[2] < tMax[a]) a = 2;
                    const float tNext = tMax[a];
                    if ((v & 0xffu) != 0u) {
                        const float s1 = tNext < tEnd ? tNext : tEnd;
                        if (s1 >= t) {
                            Span s{t, s1, Rgba8(v), enteredAxis, Coord(c[0], c[1], c[2])};
                            if (!visit(s)) {
                                done = true;
                                break;
                            }
                        }
                    }
                    if (tNext >= tEnd) {
                        done = true;
                        break;
                    }
                    t = tNext;
                    c[a] += d[a] > 0.0f ? 1 : -1;
                    enteredAxis = int8_t(a);
                    if (c[a] < amin[a] || c[a] > amax[a]) {
                        done = true;
                        break;
                    }
                    if (c[a] < cell[a] || c[a] >= cell[a] + size) break; // left the brick
                    if (steps >= maxSteps) {
                        done = true;
                        break;
                    }
                    ++steps;
                    tMax[a] = faceCrossing(float(d[a] > 0.0f ? c[a] + 1 : c[a]), o[a], inv[a]);
                }
                if (done) break;
                p[0] = c[0];
                p[1] = c[1];
                p[2] = c[2];
                continue;
            }
        }
        int exitAxis = 0;
        const float tExit = cellExit(r, cell, size, exitAxis);
        const float t1 = tExit < tEnd ? tExit : tEnd;
        if ((colour & 0xffu) != 0u && t1 >= t) {
            Span s{t, t1, Rgba8(colour), enteredAxis, Coord(p[0], p[1], p[2])};
            if (!visit(s)) break;
        }
        if (tExit >= tEnd) break;
        int32_t q[3];
        neighbourVoxel(r, cell, size, p, tExit, exitAxis, q);
        if (q[exitAxis] < amin[exitAxis] || q[exitAxis] > amax[exitAxis]) break;
        p[0] = q[0];
        p[1] = q[1];
        p[2] = q[2];
        t = tExit;
        enteredAxis = int8_t(exitAxis);
    }
    return steps;
}

} // namespace vdbvox
