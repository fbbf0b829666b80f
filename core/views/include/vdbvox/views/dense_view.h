// views/dense_view.h — the dense backend's render view: a flat voxel array.
//
// Runs on: host and device.  Trivially copyable; it holds one base pointer to
// the voxel array (host memory for the CPU renderer; the CUDA renderer binds it
// to its device copy with withBuffer()).  The view never owns the memory.
//
// Traversal is a 3D DDA (Amanatides & Woo 1987) clipped to the tight bounds of
// the active voxels, which is the dense backend's only empty-space skipping.
#pragma once

#include "vdbvox/base/coord.h"
#include "vdbvox/base/ray.h"
#include "vdbvox/base/voxel.h"
#include "vdbvox/views/span.h"

#include <cstdint>
#include <type_traits>

namespace vdbvox {

struct DenseView {
    const uint32_t* data = nullptr; ///< x fastest, then y, then z
    Coord origin{0, 0, 0};          ///< index of data[0]
    int32_t nx = 0, ny = 0, nz = 0; ///< array dimensions
    CoordBBox activeBounds;         ///< tight box of the active voxels (may be empty)

    /// The one buffer the view reads (its upload is one copy of it).
    VDBVOX_HOSTDEV const void* buffer() const { return data; }
    VDBVOX_HOSTDEV uint64_t bufferBytes() const { return uint64_t(nx) * uint64_t(ny) * uint64_t(nz) * 4u; }
    /// The same view over a copy of buffer() elsewhere (device memory).
    VDBVOX_HOSTDEV DenseView withBuffer(const void* p) const
    {
        DenseView v = *this;
        v.data = static_cast<const uint32_t*>(p);
        return v;
    }

    VDBVOX_HOSTDEV CoordBBox bounds() const { return activeBounds; }

    VDBVOX_HOSTDEV Rgba8 value(const Coord& c) const
    {
        const int32_t x = c.x - origin.x, y = c.y - origin.y, z = c.z - origin.z;
        if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return Rgba8();
        return Rgba8(data[(int64_t(z) * ny + y) * nx + x]);
    }

    /// Visits the non-empty voxels the ray passes through, nearest first.
    /// `visit(const Span&)` returns false to stop.  Returns the number of DDA
    /// steps taken (the per-pixel cost the statistics and heatmap report).
    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (activeBounds.empty()) return 0;
        Vec3 lo, hi;
        indexBoxCorners(activeBounds, lo, hi);
        float t0, t1;
        if (!clipRayToBox(ray, lo, hi, t0, t1)) return 0;

        DdaState dda;
        dda.start(ray, t0, activeBounds);
        uint32_t steps = 0;
        while (dda.t < t1) {
            ++steps;
            const Rgba8 v =
                Rgba8(data[(int64_t(dda.c[2] - origin.z) * ny + (dda.c[1] - origin.y)) * nx + (dda.c[0] - origin.x)]);
            const float tNext = dda.nextT() < t1 ? dda.nextT() : t1;
            if (!v.isEmpty()) {
                Span s{dda.t, tNext, v, dda.enteredAxis, Coord(dda.c[0], dda.c[1], dda.c[2])};
                if (!visit(s)) break;
            }
            if (!dda.advance(activeBounds)) break;
        }
        return steps;
    }
};
static_assert(std::is_trivially_copyable_v<DenseView>);

} // namespace vdbvox
