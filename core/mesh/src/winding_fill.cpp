// winding_fill.cpp — stretches of voxel columns decided by winding number (host, TBB).
#include "winding_fill.h"

#include "vdbvox/base/progress.h"
#include "vdbvox/mesh/solid_voxelizer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace vdbvox {

void WindingCounters::add(const WindingCounters& o)
{
    evaluations += o.evaluations;
    close += o.close;
    undecided += o.undecided;
    stretches += o.stretches;
    voxelByVoxel += o.voxelByVoxel;
    predictedColumns += o.predictedColumns;
    mispredictedColumns += o.mispredictedColumns;
}

void WindingCounters::reportTo(SolidReport& report) const
{
    report.evaluations = evaluations;
    report.closeEvaluations = close;
    report.undecidedEvaluations = undecided;
    report.stretches = stretches;
    report.stretchesVoxelByVoxel = voxelByVoxel;
    report.predictedColumns = predictedColumns;
    report.mispredictedColumns = mispredictedColumns;
}

bool windingInside(const WindingNumber& tree, const DVec3& q, WindingCounters& counters)
{
    // Three looks, each closer and dearer, until the value is farther from
    // 0.5 than the look's error: most points are nowhere near a film.
    ++counters.evaluations;
    WindingValue v = tree.evaluate(q, kWindingCheckBeta);
    if (std::abs(v.w - 0.5) >= kWindingFirstBand) return v.w >= 0.5;
    ++counters.evaluations;
    v = tree.evaluate(q, kWindingDecideBeta);
    if (std::abs(v.w - 0.5) >= kWindingCloseBand) return v.w >= 0.5;
    ++counters.evaluations;
    ++counters.close;
    v = tree.evaluate(q, kWindingCloseBeta);
    if (std::abs(v.w - 0.5) < kWindingUndecided) ++counters.undecided;
    return v.w >= 0.5;
}

namespace {

/// Inside voxels [z0, z1] of column (x, y) with one colour: the fill records
/// runs, not voxels (a 512^3 solid has ~100x fewer of them), and writes the
/// records once, in parallel, straight into place at the end.
using VoxelRun = SolidRun;

/// Appends [z0, z1] to a row's runs.  A column's runs come in rising z; a
/// voxel already recorded keeps its first colour (an occupied boundary may
/// repeat), and a run that continues the last one in its colour extends it.
void appendRun(std::vector<VoxelRun>& runs, int32_t y, int32_t z0, int32_t z1, uint32_t colour)
{
    VoxelRun* last = runs.empty() || runs.back().y != y ? nullptr : &runs.back();
    if (last) z0 = std::max(z0, last->z1 + 1);
    if (z0 > z1) return;
    if (last && last->z1 + 1 == z0 && last->colour == colour) last->z1 = z1;
    else runs.push_back({y, z0, z1, colour});
}

/// The careful way: each stretch decided by its ends and middle, bisected
/// where they disagree.
void carefulColumn(const WindingNumber& tree, const Transform& frame, int32_t x, int32_t y, int32_t bz0, int32_t bz1,
                   const std::vector<StretchBoundary>& bounds, const CoordBBox& extent, std::vector<VoxelRun>& out,
                   WindingCounters& counters)
{
    auto at = [&](int32_t z) { return frame.indexToWorld(DVec3(x + 0.5, y + 0.5, z + 0.5)); };
    auto query = [&](int32_t z) { return windingInside(tree, at(z), counters); };
    auto stretch = [&](int32_t s, int32_t e, uint32_t colour) {
        s = std::max(s, bz0);
        e = std::min(e, bz1);
        if (s > e) return;
        ++counters.stretches;
        auto emit = [&](int32_t a, int32_t b) { appendRun(out, y, a, b, colour); };
        const bool first = query(s);
        if (s == e) {
            if (first) emit(s, s);
            return;
        }
        const bool last = query(e);
        const int32_t m = s + (e - s) / 2;
        const bool mid = e - s >= 2 ? query(m) : last;
        if (first == last && mid == first) {
            if (first) emit(s, e);
            return;
        }
        // The samples disagree: w crosses 0.5 in the stretch, off the
        // surface (a hole's film).  Bisect each half whose ends disagree.
        ++counters.voxelByVoxel;
        auto half = [&](int32_t a, bool sa, int32_t b, bool sb) { // [a, b], sides known at both ends
            if (a > b) return;
            if (sa == sb) {
                if (sa) emit(a, b);
                return;
            }
            int32_t l = a, h = b; // side(l) = sa, side(h) = sb
            // Probes next to the film sit near 0.5 by construction: the fast
            // value decides them (a voxel either side is within its error).
            while (h - l > 1) {
                const int32_t probe = l + (h - l) / 2;
                ++counters.evaluations;
                const bool side = tree.evaluate(at(probe), kWindingDecideBeta).w >= 0.5;
                (side == sa ? l : h) = probe;
            }
            if (sa) emit(a, l);
            else emit(h, b);
        };
        if (e - s >= 2) {
            half(s, first, m, mid);
            if (m + 1 <= e) half(m + 1, m + 1 == e ? last : query(m + 1), e, last);
        } else {
            half(s, first, e, last);
        }
    };
    int32_t start = extent.min.z;
    uint32_t colour = bounds.empty() ? kDefaultMeshColour.packed() : bounds.front().colour;
    for (const StretchBoundary& b : bounds) {
        stretch(start, b.z - 1, colour);
        colour = b.colour;
        if (b.occupied) {
            appendRun(out, y, b.z, b.z, b.colour);
            start = std::max(start, b.z + 1);
        } else {
            start = std::max(start, b.z);
        }
    }
    stretch(start, extent.max.z, colour);
}

} // namespace

WindingFillResult fillByWinding(const WindingNumber& tree, const Transform& treeFrame, const CoordBBox& extent,
                                const DVec3& lo, const DVec3& hi,
                                const std::function<void(int32_t, int32_t, std::vector<StretchBoundary>&)>& boundaries,
                                const std::function<bool(int32_t, int32_t)>& predictable, tbb::task_arena& arena)
{
    // Columns that touch the surface's box; outside them nothing is inside.
    auto range = [&](int axis, int32_t& a, int32_t& b) {
        a = std::max(extent.min[axis], int32_t(std::floor(std::max(lo[axis], -1e9))));
        b = std::min(extent.max[axis], int32_t(std::floor(std::min(hi[axis], 1e9))));
    };
    int32_t x0, x1, y0, y1;
    range(0, x0, x1);
    range(1, y0, y1);
    // Voxels whose centre lies in the box along z.
    const int32_t bz0 = std::max(extent.min.z, int32_t(std::ceil(lo.z - 0.5)));
    const int32_t bz1 = std::min(extent.max.z, int32_t(std::floor(hi.z - 0.5)));
    WindingFillResult result;
    if (x0 > x1 || y0 > y1) return result;
    const size_t rows = size_t(x1 - x0 + 1), cols = size_t(y1 - y0 + 1);
    auto inBox = [&](int32_t x, int32_t y) {
        return x + 0.5 >= lo.x && x + 0.5 <= hi.x && y + 0.5 >= lo.y && y + 0.5 <= hi.y && bz0 <= bz1;
    };

    // Prediction: stretch k of a column holds J_k = the sum of the jumps below
    // it (w below the box is within 0.5 of 0, and the continuous part of w is
    // small away from films).  `checkMiddles` also measures w in the middle of
    // every long stretch.  False when the column cannot be predicted.
    auto predict = [&](int32_t x, int32_t y, const std::vector<StretchBoundary>& bs, bool checkMiddles,
                       std::vector<VoxelRun>* dst, WindingCounters& c) {
        int predicted = 0;
        for (const StretchBoundary& b : bs) {
            if (b.jump == 0) return false;
            predicted += b.jump;
        }
        if (predicted != 0) return false; // w changes along the column by more than its crossings: a film
        int32_t start = bz0;
        uint32_t colour = bs.empty() ? kDefaultMeshColour.packed() : bs.front().colour;
        auto take = [&](int32_t s, int32_t e) {
            s = std::max(s, bz0);
            e = std::min(e, bz1);
            if (s > e) return true;
            if (checkMiddles && e - s >= 4) {
                ++c.evaluations;
                const double w = tree.evaluate(treeFrame.indexToWorld(DVec3(x + 0.5, y + 0.5, s + (e - s) / 2 + 0.5)),
                                               kWindingCheckBeta)
                                     .w;
                if (std::abs(w - predicted) > kPredictionSlack) return false;
            }
            if (dst && predicted >= 1) appendRun(*dst, y, s, e, colour);
            return true;
        };
        for (const StretchBoundary& b : bs) {
            if (!take(start, b.z - 1)) return false;
            predicted += b.jump;
            colour = b.colour;
            start = std::max(start, b.z);
        }
        return take(start, bz1);
    };

    // Pass 1: every second column in x and y checks its middles; a column
    // whose check fails (a film passes it) marks its neighbours within
    // kFilmReach for the careful way.  A film wider than the lattice spacing
    // beyond the feature edges' margin is always seen by a lattice column.
    constexpr int32_t kLattice = 2, kFilmReach = 2;
    std::vector<uint8_t> careful(rows * cols, 0);
    std::vector<WindingCounters> rowCounters(rows);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), rows, [&](size_t r) {
            const int32_t x = x0 + int32_t(r);
            if ((x - x0) % kLattice) return;
            std::vector<StretchBoundary> bounds;
            for (int32_t y = y0; y <= y1; y += kLattice) {
                if (!inBox(x, y) || !predictable(x, y)) continue;
                bounds.clear();
                boundaries(x, y, bounds);
                if (predict(x, y, bounds, true, nullptr, rowCounters[r])) continue;
                for (int32_t dx = -kFilmReach; dx <= kFilmReach; ++dx)
                    for (int32_t dy = -kFilmReach; dy <= kFilmReach; ++dy) {
                        const int64_t cx = int64_t(x - x0) + dx, cy = int64_t(y - y0) + dy;
                        if (cx >= 0 && cy >= 0 && cx < int64_t(rows) && cy < int64_t(cols))
                            careful[size_t(cx) * cols + size_t(cy)] = 1; // benign race: every writer stores 1
                    }
            }
        });
    });

    // Pass 2: every column, predicted or careful.
    std::vector<std::vector<VoxelRun>> rowRuns(rows);
    Progress progress("voxelizing (solid, winding number)", rows);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), rows, [&](size_t r) {
            progress.advance();
            const int32_t x = x0 + int32_t(r);
            std::vector<VoxelRun>& out = rowRuns[r];
            WindingCounters& counters = rowCounters[r];
            std::vector<StretchBoundary> bounds;
            for (int32_t y = y0; y <= y1; ++y) {
                bounds.clear();
                boundaries(x, y, bounds);
                const bool columnInBox = inBox(x, y);
                if (!columnInBox) {
                    for (const StretchBoundary& b : bounds)
                        if (b.occupied) appendRun(out, y, b.z, b.z, b.colour);
                    continue;
                }
                if (!careful[size_t(r) * cols + size_t(y - y0)] && predictable(x, y)) {
                    const size_t mark = out.size();
                    if (predict(x, y, bounds, false, &out, counters)) {
                        ++counters.predictedColumns;
                        continue;
                    }
                    out.resize(mark);
                }
                ++counters.mispredictedColumns;
                carefulColumn(tree, treeFrame, x, y, bz0, bz1, bounds, extent, out, counters);
            }
        });
    });
    progress.finish();
    for (size_t r = 0; r < rows; ++r) result.counters.add(rowCounters[r]);
    result.runs = SolidRuns(x0, std::move(rowRuns));
    return result;
}

} // namespace vdbvox
