// solid_runs.cpp — a solid kept as runs along z, expanded into voxels whole
// or a box at a time (host, TBB).
#include "vdbvox/mesh/solid_voxelizer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

namespace vdbvox {

SolidRuns::SolidRuns(int32_t firstX, std::vector<std::vector<SolidRun>> rows) : mFirstX(firstX), mRows(std::move(rows))
{
    for (const auto& row : mRows) {
        mRuns += row.size();
        for (const SolidRun& run : row) mVoxels += uint64_t(run.z1 - run.z0 + 1);
    }
}

void SolidRuns::voxelsIn(const CoordBBox& box, VoxelRecords& out) const
{
    if (box.empty()) return;
    const int64_t first = std::max<int64_t>(box.min.x, mFirstX);
    const int64_t last = std::min<int64_t>(box.max.x, int64_t(mFirstX) + int64_t(mRows.size()) - 1);
    // Counted first, so the records are written once into place.
    auto eachRun = [&](auto&& fn) {
        for (int64_t x = first; x <= last; ++x) {
            const std::vector<SolidRun>& row = mRows[size_t(x - mFirstX)];
            auto it = std::lower_bound(row.begin(), row.end(), box.min.y,
                                       [](const SolidRun& r, int32_t y) { return r.y < y; });
            for (; it != row.end() && it->y <= box.max.y; ++it) {
                const int32_t z0 = std::max(it->z0, box.min.z), z1 = std::min(it->z1, box.max.z);
                if (z0 <= z1) fn(int32_t(x), *it, z0, z1);
            }
        }
    };
    size_t n = 0;
    eachRun([&](int32_t, const SolidRun&, int32_t z0, int32_t z1) { n += size_t(z1 - z0 + 1); });
    size_t o = out.size();
    out.resize(o + n);
    eachRun([&](int32_t x, const SolidRun& run, int32_t z0, int32_t z1) {
        const Rgba8 colour(run.colour);
        for (int32_t z = z0; z <= z1; ++z) out[o++] = {Coord(x, run.y, z), colour};
    });
}

bool SolidRuns::uniformIn(const CoordBBox& box, uint32_t& colour) const
{
    if (box.empty() || box.min.x < mFirstX || int64_t(box.max.x) >= int64_t(mFirstX) + int64_t(mRows.size()))
        return false;
    bool first = true;
    for (int32_t x = box.min.x; x <= box.max.x; ++x) {
        const std::vector<SolidRun>& row = mRows[size_t(x - mFirstX)];
        auto it =
            std::lower_bound(row.begin(), row.end(), box.min.y, [](const SolidRun& r, int32_t y) { return r.y < y; });
        for (int32_t y = box.min.y; y <= box.max.y; ++y) {
            // The run of column y holding box.min.z must reach box.max.z.
            while (it != row.end() && it->y == y && it->z1 < box.min.z) ++it;
            if (it == row.end() || it->y != y || it->z0 > box.min.z || it->z1 < box.max.z) return false;
            if (first) colour = it->colour;
            else if (it->colour != colour) return false;
            first = false;
            while (it != row.end() && it->y == y) ++it; // to the next column
        }
    }
    return !first;
}

VoxelRecords SolidRuns::voxels(int threads) const
{
    std::vector<size_t> rowStart(mRows.size() + 1, 0);
    for (size_t r = 0; r < mRows.size(); ++r) {
        size_t n = 0;
        for (const SolidRun& run : mRows[r]) n += size_t(run.z1 - run.z0 + 1);
        rowStart[r + 1] = rowStart[r] + n;
    }
    VoxelRecords out(rowStart.back());
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] {
        tbb::parallel_for(size_t(0), mRows.size(), [&](size_t r) {
            const int32_t x = mFirstX + int32_t(r);
            VoxelRecord* o = out.data() + rowStart[r];
            for (const SolidRun& run : mRows[r]) {
                const Rgba8 colour(run.colour);
                for (int32_t z = run.z0; z <= run.z1; ++z) *o++ = {Coord(x, run.y, z), colour};
            }
        });
    });
    return out;
}

} // namespace vdbvox
