// animation.cpp — frame-by-frame voxel edits through the backend's own edit operations (host).
#include "vdbvox/procedural/animation.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/volume/volume.h"
#include "vdbvox/procedural/scene_node.h"
#include "vdbvox/procedural/generate.h"

namespace vdbvox {

EditKind parseEditKind(const std::string& text)
{
    if (text == "none") return EditKind::None;
    if (text == "carve") return EditKind::Carve;
    if (text == "grow") return EditKind::Grow;
    if (text == "move") return EditKind::Move;
    throw UsageError("unknown edit '" + text + "' (known: none, carve, grow, move)");
}

const char* editKindName(EditKind kind)
{
    switch (kind) {
    case EditKind::None: return "none";
    case EditKind::Carve: return "carve";
    case EditKind::Grow: return "grow";
    case EditKind::Move: return "move";
    }
    return "?";
}

DVec3 AnimationEdit::offsetAt(int frame, int frames) const
{
    const double t = frames > 1 ? double(frame) / double(frames - 1) : 0.0;
    return from + (to - from) * t;
}

EditStats applyAnimationEdit(Volume& volume, const AnimationEdit& edit, int frame, int frames, int threads)
{
    EditStats stats;
    if (edit.kind == EditKind::None) return stats;
    VDBVOX_CHECK(edit.tool, "the animation edit has no tool shape");
    Stopwatch sw;
    const auto placed = makeTranslated(edit.tool, edit.offsetAt(frame, frames));
    switch (edit.kind) {
    case EditKind::Carve: stats.voxelsWritten = generateInto(volume, *placed, threads, true).voxelsSet; break;
    case EditKind::Grow: stats.voxelsWritten = generateInto(volume, *placed, threads, false).voxelsSet; break;
    case EditKind::Move:
        if (frame > 0) {
            const auto previous = makeTranslated(edit.tool, edit.offsetAt(frame - 1, frames));
            stats.voxelsWritten += generateInto(volume, *previous, threads, true).voxelsSet;
        }
        stats.voxelsWritten += generateInto(volume, *placed, threads, false).voxelsSet;
        break;
    case EditKind::None: break;
    }
    volume.activeVoxelCount(); // completes deferred merges inside the timing
    stats.milliseconds = sw.milliseconds();
    return stats;
}

} // namespace vdbvox
