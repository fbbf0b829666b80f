// batch_jobs.h — the jobs of a batch: what `vdbvox batch` and the Python
// runner (vdbvox.batch, in-process or on Ray) plan, run and record the same
// way, so a dataset half done by one is finished by the other.  Runs on: host.
//
// A job is one conversion (what `vdbvox convert IN OUT` does with its
// options: the same front-end calls, so the same bytes) or one frame of a
// turntable (one render of a volume loaded once per process).  Jobs travel
// as JSON (toJson / jobFromJson) between the planner and a Ray worker.
//
// Resuming: a finished job leaves, beside its output (written atomically),
// OUTPUT.vdbvox-job: the hash of the input's bytes and the job's canonical
// options.  A job whose output and matching record exist is skipped; a batch
// killed mid-way leaves at worst an output without its record, which is
// recomputed.  Sharding: job i of a batch belongs to shard key() % N — a hash
// of its input, output and options, so reordering a manifest moves no job.
#pragma once

#include "mesh_input.h"
#include "render_options.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vdbvox::cli {

/// A turntable: `frames` renders of one volume with the camera orbiting a
/// full turn, written as PREFIX_0000.FORMAT ... in `outputDir`, then
/// assembled into PREFIX.gif.
struct TurntableSpec {
    std::string input;     ///< a voxel file, or a mesh voxelized at mesh.res
    std::string outputDir; ///< created
    std::string prefix = "frame";
    std::string format = "png";
    int frames = 36;
    int fps = 24;
    bool gif = true;
    std::string backend;        ///< the volume's backend ("" = the file's own; octree for meshes)
    std::string device = "cpu"; ///< cpu or cuda
    MeshVoxelizeOptions mesh;   ///< mesh inputs: how they are voxelized
    ViewOptions view;           ///< view.orbit is where the turn starts

    TurntableSpec() { view.size = "640x360"; } // frames are previews: smaller than render's 1280x720
};

/// What a batch is made of: a manifest, a glob with an output template, or a
/// turntable; defaults for every job; the shard to run.
struct BatchRequest {
    std::string manifest;
    std::string glob;
    std::string outputTemplate; ///< with glob: {stem} {name} {dir} {index}
    std::string backend;        ///< conversions: the backend of every output ("" = from the extension)
    MeshVoxelizeOptions mesh;   ///< conversions: the defaults a manifest line may override
    bool turntable = false;
    TurntableSpec spin;
    std::string shard; ///< "i/N", "" = all
};

struct BatchJob {
    enum class Kind { Convert, Frame };
    Kind kind = Kind::Convert;
    size_t index = 0; ///< position in the whole batch (before sharding)
    std::string input, output;
    std::string backend;
    MeshVoxelizeOptions mesh;
    // Frames only:
    int frame = 0;
    ViewOptions view; ///< the frame's own camera (orbit included)
    std::string device = "cpu";

    /// The options as canonical text: part of the record and of the shard key.
    std::string optionsText() const;
    uint64_t key() const;
};

/// The jobs of `request`, in order, sharded; throws UsageError/Error (with
/// the manifest's file and line) for a bad request.  Two jobs writing one
/// file are refused.
std::vector<BatchJob> planBatch(const BatchRequest& request);

/// Runs one job (skipping it when its record says it is done) and returns its
/// JSON line: index, status (ok, skipped, failed), input, output, ms, and
/// error + retryable, or bytes (+ voxels for conversions).  Never throws for
/// a job's own failure; `threads` bounds the job's threading.
nlohmann::ordered_json runBatchJob(const BatchJob& job, int threads);

/// Whether a failed line's cause may pass on a rerun (memory, Ctrl-C).
bool lineFailed(const nlohmann::ordered_json& line);
bool lineRetryable(const nlohmann::ordered_json& line);

/// Writes the turntable's GIF from its frames on disk, in order; returns its path.
std::string assembleTurntableGif(const TurntableSpec& spec);
/// Whether the request writes a GIF once every frame is done.
bool wantsTurntableGif(const BatchRequest& request);

/// Batch exit codes (0 = every job ok or skipped).
constexpr int kBatchExitSomeFailed = 3;    ///< a job failed for good (bad input): rerunning will not help
constexpr int kBatchExitSomeRetryable = 4; ///< every failure may pass on a rerun (memory, Ctrl-C)

/// The JSON form of requests and jobs, for the Python runner: the keys are
/// the manifest's (input, output, res, voxel_size, padding, solid, thin,
/// backend) plus the turntable's and the view's (size, fov, mode, shadows,
/// lights, ...).  Unknown keys are errors naming the known ones.
BatchRequest requestFromJson(const nlohmann::json& j);
nlohmann::json toJson(const BatchJob& job);
BatchJob jobFromJson(const nlohmann::json& j);

} // namespace vdbvox::cli
