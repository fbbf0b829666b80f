// animation.h — voxel edits advanced frame by frame (SPEC use case 12): a
// tool shape travels along a path and carves, grows or moves through the
// volume, each step through the backend's own edit operation (insertBatch with
// values, or with empty values to erase).
//
// Runs on: host.  applyAnimationEdit() is not thread-safe for one volume (it
// edits it); it evaluates the tool in parallel like generateInto().
#pragma once

#include "vdbvox/base/math.h"
#include "vdbvox/procedural/scene_node.h"

#include <memory>
#include <string>

namespace vdbvox {

class Volume;

enum class EditKind {
    None,  ///< the volume stays as it is (camera motion only)
    Carve, ///< erase the tool at each frame's position: a tunnel
    Grow,  ///< insert the tool at each frame's position: a trail
    Move,  ///< erase the tool at the previous position, insert it at the new one
};
EditKind parseEditKind(const std::string& text); ///< "none|carve|grow|move"
const char* editKindName(EditKind kind);

struct AnimationEdit {
    EditKind kind = EditKind::Carve;
    std::shared_ptr<const SceneNode> tool; ///< placed relative to the world origin
    DVec3 from{-1.0, 0.0, 0.0};            ///< tool offset at the first frame
    DVec3 to{1.0, 0.0, 0.0};               ///< ... and at the last

    /// The tool's offset at `frame` of `frames` (linear; one frame sits at `from`).
    DVec3 offsetAt(int frame, int frames) const;
};

struct EditStats {
    uint64_t voxelsWritten = 0; ///< records handed to the backend (set or erased)
    double milliseconds = 0.0;  ///< the edit including the backend's own completion (flushes, merges)
};

/// Applies frame `frame`'s edit.  The backend's deferred work (the octree's
/// buffered merge) is completed inside the timing, so the cost is the edit's.
EditStats applyAnimationEdit(Volume& volume, const AnimationEdit& edit, int frame, int frames, int threads = 0);

} // namespace vdbvox
