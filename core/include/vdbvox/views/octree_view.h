// views/octree_view.h — the MX octree's byte layout and its render view.
//
// Runs on: host and device.  The layout is one contiguous, pointer-free
// buffer: the same bytes are the in-memory structure, the .mxo payload and the
// device copy (uploaded with one memcpy).  The octree backend
// (octree_backend/) builds, edits and validates it; this header only reads it.
//
// Layout (see docs/ARCHITECTURE.md, "MX octree"):
//  - the root covers the cube [origin, origin + 2^depth)^3; a node at level L
//    covers 2^L voxels per axis; voxels are level 0; the root is level `depth`;
//  - each level L >= 1 stores its nodes in Morton order (= breadth-first
//    order).  A node has an internal-child mask (children that are nodes) and
//    a leaf-child mask (children that are uniform cells with one colour):
//    missing children are empty.  Children of a level-1 node are voxels, so
//    its internal mask is 0;
//  - masks of 8 consecutive nodes share one OctreeGroup with two prefix
//    counts, so a child's index is found with a single popcount — there are
//    no child pointers at all (Laine & Karras use popcount within a node; we
//    extend it across nodes, which removes the 32-bit child offset per node);
//  - per level: the groups, an aggregated colour per node (level of detail)
//    and the colours of its leaf children in child order.
// Every internal node with eight leaf children of one colour has been merged
// into its parent, so the tree is the minimal MX octree of its voxels.
#pragma once

#include "vdbvox/coord.h"
#include "vdbvox/platform.h"
#include "vdbvox/ray.h"
#include "vdbvox/views/span.h"
#include "vdbvox/voxel.h"

#include <cfloat>
#include <cstdint>
#include <type_traits>

namespace vdbvox {

/// Deepest tree the layout addresses: 2^20 voxels per axis (Morton keys keep 21 bits).
constexpr int kOctreeMaxDepth = 20;

/// Masks and prefix counts of 8 consecutive nodes of one level (24 bytes).
struct OctreeGroup {
    uint64_t internalMasks; ///< byte j: internal-child mask of node 8g+j
    uint64_t leafMasks;     ///< byte j: leaf-child mask of node 8g+j
    uint32_t internalBase;  ///< internal children of all nodes before this group
    uint32_t leafBase;      ///< leaf children of all nodes before this group
};
static_assert(sizeof(OctreeGroup) == 24);

/// Where one level's arrays live in the buffer (byte offsets from its start).
struct OctreeLevel {
    uint32_t nodeCount;
    uint32_t leafCount;
    uint64_t groupsOffset;  ///< OctreeGroup[ceil(nodeCount / 8)]
    uint64_t coloursOffset; ///< uint32_t[nodeCount] aggregated colour per node
    uint64_t leavesOffset;  ///< uint32_t[leafCount] colours of the leaf children
};
static_assert(sizeof(OctreeLevel) == 32);

/// Flags of OctreeHeader.
enum OctreeFlags : uint32_t {
    kOctreeEmpty = 1u << 0,      ///< no voxel at all
    kOctreeRootIsLeaf = 1u << 1, ///< the whole cube is one colour (rootColour)
};

/// The first bytes of the buffer.  levels[L] is used for 1 <= L <= depth.
struct OctreeHeader {
    uint32_t depth;
    uint32_t flags;
    int32_t origin[3];
    uint32_t rootColour;
    int32_t boundsMin[3];
    int32_t boundsMax[3];
    uint64_t activeVoxels;
    uint64_t bufferBytes;
    OctreeLevel levels[kOctreeMaxDepth + 1];
};
static_assert(sizeof(OctreeHeader) % 8 == 0);
static_assert(std::is_trivially_copyable_v<OctreeHeader>);

struct OctreeView {
    const uint8_t* base = nullptr; ///< start of the buffer (host or device memory)
    OctreeHeader header{};         ///< copy of the buffer's header (kernel-parameter friendly)
    int32_t lodLevel = 0;          ///< render cells no finer than 2^lodLevel (0: full detail)

    VDBVOX_HOSTDEV OctreeView withData(const uint8_t* p) const
    {
        OctreeView v = *this;
        v.base = p;
        return v;
    }

    VDBVOX_HOSTDEV CoordBBox bounds() const
    {
        if (header.flags & kOctreeEmpty) return CoordBBox();
        return CoordBBox(Coord(header.boundsMin[0], header.boundsMin[1], header.boundsMin[2]),
                         Coord(header.boundsMax[0], header.boundsMax[1], header.boundsMax[2]));
    }

    VDBVOX_HOSTDEV const OctreeGroup& group(int level, uint32_t node) const
    {
        return reinterpret_cast<const OctreeGroup*>(base + header.levels[level].groupsOffset)[node >> 3];
    }
    VDBVOX_HOSTDEV uint32_t nodeColour(int level, uint32_t node) const
    {
        return reinterpret_cast<const uint32_t*>(base + header.levels[level].coloursOffset)[node];
    }
    VDBVOX_HOSTDEV uint32_t leafColour(int level, uint32_t index) const
    {
        return reinterpret_cast<const uint32_t*>(base + header.levels[level].leavesOffset)[index];
    }

    /// What a child slot holds.
    enum class Child : uint8_t { Empty, Leaf, Node };
    struct ChildRef {
        Child kind;
        uint32_t index; ///< node index at level-1 (Node) or leaf colour index at `level` (Leaf)
    };
    /// Child `c` (0..7) of node `node` at `level`: one group load and one popcount.
    VDBVOX_HOSTDEV ChildRef child(int level, uint32_t node, int c) const
    {
        const OctreeGroup& g = group(level, node);
        const int bit = int(node & 7u) * 8 + c;
        const uint64_t below = (uint64_t(1) << bit) - 1;
        if ((g.internalMasks >> bit) & 1u)
            return {Child::Node, g.internalBase + uint32_t(popcount64(g.internalMasks & below))};
        if ((g.leafMasks >> bit) & 1u) return {Child::Leaf, g.leafBase + uint32_t(popcount64(g.leafMasks & below))};
        return {Child::Empty, 0};
    }

    /// The colour of the deepest cell containing c (the thesis's getValue), honouring lodLevel.
    VDBVOX_HOSTDEV Rgba8 value(const Coord& c) const
    {
        const uint32_t flags = header.flags;
        if (flags & kOctreeEmpty) return Rgba8();
        const int32_t x = c.x - header.origin[0], y = c.y - header.origin[1], z = c.z - header.origin[2];
        const int32_t size = int32_t(1) << header.depth;
        if (x < 0 || y < 0 || z < 0 || x >= size || y >= size || z >= size) return Rgba8();
        if (flags & kOctreeRootIsLeaf) return Rgba8(header.rootColour);
        uint32_t node = 0;
        for (int level = int(header.depth); level >= 1; --level) {
            if (level <= lodLevel) return Rgba8(nodeColour(level, node));
            const int b = level - 1;
            const int ci = ((x >> b) & 1) | (((y >> b) & 1) << 1) | (((z >> b) & 1) << 2);
            const ChildRef ch = child(level, node, ci);
            if (ch.kind == Child::Empty) return Rgba8();
            if (ch.kind == Child::Leaf) return Rgba8(leafColour(level, ch.index));
            node = ch.index;
        }
        return Rgba8(); // unreachable: level-1 children are leaves
    }

    /// Visits the non-empty cells along the ray, nearest first; each uniform
    /// cell (however large) is one span.  Returns the number of cells visited.
    ///
    /// Traversal: descend to the cell containing the current point, report or
    /// skip it whole, step to the neighbouring cell across the exit face, then
    /// pop only to the common ancestor of the two cells — found from the
    /// highest differing coordinate bit — so empty space of any size costs one
    /// step and no descent restarts from the root.
    template <class Visitor>
    VDBVOX_HOSTDEV uint32_t march(const Ray& ray, Visitor& visit) const
    {
        if (header.flags & kOctreeEmpty) return 0;
        const CoordBBox active = bounds();
        Vec3 lo, hi;
        indexBoxCorners(active, lo, hi);
        float t, tEnd;
        if (!clipRayToBox(ray, lo, hi, t, tEnd)) return 0;

        // Floats are in absolute index space and crossings use faceCrossing(),
        // exactly as the dense DDA does, so both pick the same voxel at every
        // tie; integer coordinates are relative to the cube for the bit tricks.
        const float o[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
        const float d[3] = {ray.dir.x, ray.dir.y, ray.dir.z};
        const int32_t org[3] = {header.origin[0], header.origin[1], header.origin[2]};
        float inv[3];
        for (int a = 0; a < 3; ++a) inv[a] = d[a] != 0.0f ? 1.0f / d[a] : 0.0f;
        const int32_t amin[3] = {active.min.x - org[0], active.min.y - org[1], active.min.z - org[2]};
        const int32_t amax[3] = {active.max.x - org[0], active.max.y - org[1], active.max.z - org[2]};

        // Entry voxel, clamped into the active box against rounding at its faces.
        int32_t p[3];
        int8_t enteredAxis = -1;
        {
            float bestEntry = -FLT_MAX;
            for (int a = 0; a < 3; ++a) {
                const int32_t v = int32_t(floorf(o[a] + d[a] * t)) - org[a];
                p[a] = v < amin[a] ? amin[a] : (v > amax[a] ? amax[a] : v);
                if (d[a] != 0.0f) {
                    const float face = d[a] > 0.0f ? float(amin[a] + org[a]) : float(amax[a] + org[a] + 1);
                    const float entry = faceCrossing(face, o[a], inv[a]);
                    if (entry > bestEntry) {
                        bestEntry = entry;
                        enteredAxis = int8_t(a);
                    }
                }
            }
            if (bestEntry < ray.tmin) enteredAxis = -1;
        }

        const int depth = int(header.depth);
        const bool rootLeaf = (header.flags & kOctreeRootIsLeaf) != 0;
        uint32_t stack[kOctreeMaxDepth + 1];
        stack[depth] = 0;
        int level = depth; // the node at stack[level] contains p
        uint32_t steps = 0;
        // Every step moves at least one voxel along the ray's direction on one
        // axis, so 3 * 2^depth steps bound any ray; the guard only protects
        // against a malformed buffer.
        const uint32_t maxSteps = 3u * (uint32_t(1) << depth) + 8u;
        while (steps < maxSteps) {
            ++steps;
            // Descend to the cell containing p: `cellLevel` is its size exponent.
            int cellLevel = 0;
            uint32_t colour = 0;
            if (rootLeaf) {
                cellLevel = depth;
                colour = header.rootColour;
            } else {
                while (true) {
                    if (level <= lodLevel) {
                        cellLevel = level;
                        colour = nodeColour(level, stack[level]);
                        break;
                    }
                    const int b = level - 1;
                    const int ci = ((p[0] >> b) & 1) | (((p[1] >> b) & 1) << 1) | (((p[2] >> b) & 1) << 2);
                    const ChildRef ch = child(level, stack[level], ci);
                    if (ch.kind == Child::Node) {
                        stack[level - 1] = ch.index;
                        --level;
                        continue;
                    }
                    cellLevel = b;
                    colour = ch.kind == Child::Leaf ? leafColour(level, ch.index) : 0u;
                    break;
                }
            }
            // Exit of the cell [cell, cell + size) along the ray; ties go to
            // the lowest axis, as in the DDA.
            const int32_t size = int32_t(1) << cellLevel;
            int32_t cell[3];
            float tExit = FLT_MAX;
            int exitAxis = 0;
            for (int a = 0; a < 3; ++a) {
                cell[a] = p[a] & ~(size - 1);
                if (d[a] == 0.0f) continue;
                const float face = float((d[a] > 0.0f ? cell[a] + size : cell[a]) + org[a]);
                const float ta = faceCrossing(face, o[a], inv[a]);
                if (ta < tExit) {
                    tExit = ta;
                    exitAxis = a;
                }
            }
            const float t1 = tExit < tEnd ? tExit : tEnd;
            if (colour != 0u && t1 >= t) {
                Span s{t, t1, Rgba8(colour), enteredAxis, Coord(p[0] + org[0], p[1] + org[1], p[2] + org[2])};
                if (!visit(s)) break;
            }
            if (tExit >= tEnd) break;
            // Step into the neighbour across the exit face.  On the other axes,
            // find the voxel the DDA would be in when it crosses that face: it
            // has crossed every face of axis a earlier than tExit, and those at
            // tExit exactly when a < exitAxis (lower axes win ties).
            int32_t q[3];
            for (int a = 0; a < 3; ++a) {
                if (a == exitAxis) {
                    q[a] = d[a] > 0.0f ? cell[a] + size : cell[a] - 1;
                    continue;
                }
                const int32_t lo = cell[a], hiv = cell[a] + size - 1;
                int32_t g = p[a];
                if (d[a] != 0.0f) {
                    g = int32_t(floorf(o[a] + d[a] * tExit)) - org[a];
                    g = g < lo ? lo : (g > hiv ? hiv : g);
                    auto crossed = [&](int32_t face) {
                        const float tf = faceCrossing(float(face + org[a]), o[a], inv[a]);
                        return tf < tExit || (tf == tExit && a < exitAxis);
                    };
                    if (d[a] > 0.0f) {
                        while (g > lo && !crossed(g)) --g;
                        while (g < hiv && crossed(g + 1)) ++g;
                    } else {
                        while (g < hiv && !crossed(g + 1)) ++g;
                        while (g > lo && crossed(g)) --g;
                    }
                }
                q[a] = g;
            }
            if (q[exitAxis] < amin[exitAxis] || q[exitAxis] > amax[exitAxis]) break;
            // Pop to the lowest common ancestor of p and q.
            const uint32_t diff = uint32_t((p[0] ^ q[0]) | (p[1] ^ q[1]) | (p[2] ^ q[2]));
            int top = 0;
            for (uint32_t v = diff; v != 0u; v >>= 1) ++top; // highest differing bit + 1
            if (top > level) level = top;
            p[0] = q[0];
            p[1] = q[1];
            p[2] = q[2];
            t = tExit;
            enteredAxis = int8_t(exitAxis);
        }
        return steps;
    }
};
static_assert(std::is_trivially_copyable_v<OctreeView>);

} // namespace vdbvox
