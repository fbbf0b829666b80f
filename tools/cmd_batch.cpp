// cmd_batch.cpp — `vdbvox batch`: many conversions, or the frames of a
// turntable, in one process: N jobs at once, skipping what an earlier run
// finished, one slice of the jobs per --shard, one JSON line per job on
// stdout and a summary, a progress bar on a terminal.  Runs on: host.
//
// What a job is, how it is recorded and skipped, and how it is sharded live
// in batch_jobs.h, shared with the Python runner (vdbvox.batch), so the two
// finish each other's batches.
#include "batch_jobs.h"
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/system.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>

namespace vdbvox::cli {

namespace {

struct BatchOptions {
    BatchRequest request;
    int jobs = 1;
    bool failFast = false;
    bool noGif = false;
};

void runBatch(const CLI::App& cmd, const BatchOptions& o)
{
    const BatchRequest& request = o.request;
    const ViewOptions& view = request.spin.view;
    checkFlags(cmd,
               request.turntable ? inputFacets(request.spin.input) | kVoxelRender | (request.spin.gif ? kGif : 0u) |
                                       renderFacets(view.mode, view.shadows, !view.rotation.empty())
                                 : 0u,
               request.turntable ? "rendering a turntable" : "running a batch");
    const std::vector<BatchJob> jobs = planBatch(request);
    if (jobs.empty()) {
        std::fprintf(stderr, "vdbvox: note: shard %s holds none of the jobs\n", request.shard.c_str());
    }
    const int workers = std::max(1, std::min<int>(o.jobs, int(jobs.size())));
    // Each job's own threads, so that N jobs do not oversubscribe the cores.
    const int threads = request.turntable ? view.threads : request.mesh.threads;
    const int threadsPerJob = std::max(1, (threads > 0 ? threads : hardwareThreads()) / workers);
    std::atomic<size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex printing;
    size_t ok = 0, skipped = 0, failed = 0, retryable = 0;
    Stopwatch total;
    Progress progress(request.turntable ? "frames" : "batch", jobs.size());
    auto worker = [&] {
        const Progress::QuietScope quiet; // one bar: the batch's
        for (size_t i; !stop && (i = next.fetch_add(1)) < jobs.size();) {
            const nlohmann::ordered_json line = runBatchJob(jobs[i], threadsPerJob);
            const std::string status = line["status"];
            {
                const std::lock_guard<std::mutex> lock(printing);
                std::fprintf(stdout, "%s\n", line.dump().c_str());
                std::fflush(stdout);
                (status == "ok" ? ok : status == "skipped" ? skipped : failed)++;
                if (lineRetryable(line)) ++retryable;
            }
            if ((lineFailed(line) && o.failFast) || interruptRequested()) stop = true;
            try {
                progress.advance();
            } catch (const Interrupted&) {
                stop = true;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (!interruptRequested()) progress.finish();
    const size_t notRun = jobs.size() - ok - skipped - failed;
    nlohmann::ordered_json summary{
        {"summary", true},           {"jobs", jobs.size()}, {"ok", ok},
        {"skipped", skipped},        {"failed", failed},    {"retryable", retryable},
        {"not_run", notRun},         {"workers", workers},  {"threads_per_job", threadsPerJob},
        {"ms", total.milliseconds()}};
    // The GIF needs every frame: a failed or sharded turntable has none.
    std::string gifError;
    if (wantsTurntableGif(request) && !jobs.empty() && failed == 0 && notRun == 0 && !interruptRequested()) {
        try {
            summary["gif"] = assembleTurntableGif(request.spin);
        } catch (const Error& e) {
            gifError = e.what();
        }
    }
    std::fprintf(stdout, "%s\n", summary.dump().c_str());
    std::fflush(stdout);
    if (interruptRequested())
        throw Interrupted(detail::concat("interrupted: ", ok + skipped, " of ", jobs.size(),
                                         " jobs done; run the same command again to finish"));
    if (failed > 0) {
        std::fprintf(stderr, "vdbvox: error: %zu of %zu jobs failed%s (their lines on stdout say why)\n", failed,
                     jobs.size(), retryable == failed ? ", each for a reason a rerun may not meet" : "");
        throw ExitStatus{retryable == failed ? kBatchExitSomeRetryable : kBatchExitSomeFailed};
    }
    if (!gifError.empty()) throw Error(gifError);
}

} // namespace

void addBatchCommand(CLI::App& app)
{
    auto o = std::make_shared<BatchOptions>();
    BatchRequest& r = o->request;
    TurntableSpec& spin = r.spin;
    CLI::App* cmd = app.add_subcommand(
        "batch", "many conversions or the frames of a turntable in one run: a JSON Lines manifest, a glob or "
                 "--turntable FILE, --jobs at once, resumable (finished jobs are skipped), --shard i/N for "
                 "clusters; one JSON line per job on stdout");
    cmd->add_option("--manifest", r.manifest,
                    "JSON Lines, one job per line: {\"input\": ..., \"output\": ..., and any of res, voxel_size, "
                    "padding, solid, thin, backend, max_memory}; relative paths are relative to the manifest's "
                    "folder");
    cmd->add_option("--glob", r.glob, "input files, e.g. 'meshes/**/*.obj' (** spans folders); quote it");
    cmd->add_option("--turntable", spin.input,
                    "render FILE (a voxel file, or a mesh voxelized at --res) from --frames cameras orbiting it "
                    "once: DIR/PREFIX_0000.png ... and DIR/PREFIX.gif, DIR from -o");
    cmd->add_option("-o,--output", r.outputTemplate,
                    "with --glob: the output of each input, with {stem} {name} {dir} {index}, e.g. "
                    "'out/{stem}.binvox'; with --turntable: the frames folder");
    cmd->add_option("--backend", r.backend,
                    "conversions: the backend of every output (default: from each output's extension); "
                    "turntables: the backend rendered (default: the file's own; octree for meshes)");
    cmd->add_option("--res", r.mesh.res, "mesh inputs: voxels along the longest axis, padding included (default 256)");
    cmd->add_option("--voxel-size", r.mesh.voxelSize, "mesh inputs: voxel edge in mesh units (instead of --res)");
    cmd->add_option("--padding", r.mesh.padding, "mesh inputs: empty voxels on every side (default 1)");
    cmd->add_option("--solid", r.mesh.solid, "mesh inputs: fill the inside (auto, exact, winding; as convert)")
        ->expected(0, 1)
        ->default_str("auto")
        ->check(CLI::IsMember({"auto", "exact", "winding"}));
    cmd->add_flag("--thin", r.mesh.thin, "mesh inputs: the thin 6-separating surface");
    cmd->add_flag("--store-normals", r.mesh.storeNormals, "mesh inputs: keep each surface voxel's normal");
    cmd->add_option("--jobs", o->jobs, "jobs at once (default 1); each gets cores / jobs threads");
    cmd->add_option("--shard", r.shard,
                    "run only slice i of N (i/N, 0-based; a job's slice follows from its input, output and "
                    "options, so it does not change when the manifest is reordered)");
    cmd->add_flag("--fail-fast", o->failFast, "stop starting jobs after the first failure");
    cmd->add_option("--frames", spin.frames, "turntable: frames in the full turn (default 36)");
    cmd->add_option("--prefix", spin.prefix, "turntable: frame file prefix: PREFIX_0000.png ..., PREFIX.gif");
    cmd->add_option("--format", spin.format, "turntable: frame image format extension (default png)");
    cmd->add_option("--fps", spin.fps, "turntable: GIF frame rate (default 24)");
    cmd->add_flag("--no-gif", o->noGif, "turntable: write the frames only");
    cmd->add_option("--device", spin.device, "turntable: render on cpu or cuda (never a silent fallback)");
    addViewOptions(*cmd, spin.view);
    cmd->get_option("--threads")->description("threads for the whole batch, shared by --jobs (default: all cores)");
    cmd->get_option("--size")->description("turntable: image size WIDTHxHEIGHT (default 640x360)");
    addMemoryOption(*cmd, r.mesh.maxMemory);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"--manifest", "--glob", "--output", "--backend", "--solid", "--thin", "--store-normals",
                             "--shard", "--fail-fast", "--turntable"})
        rules.always(flag);
    rules.always("--res").range(1, 1 << 16);
    rules.always("--voxel-size").atLeast(0.0, true);
    rules.always("--padding").range(0, 64);
    rules.always("--jobs").range(1, 1024);
    for (const char* flag : {"--frames", "--prefix", "--format", "--no-gif", "--device"})
        rules.when(flag, kVoxelRender, "--turntable");
    rules.when("--fps", kGif, "the turntable's GIF (not with --no-gif)").range(1, 100);
    cmd->callback([cmd, o] {
        BatchRequest& req = o->request;
        req.turntable = !req.spin.input.empty();
        if (req.turntable) {
            req.spin.outputDir = req.outputTemplate;
            req.outputTemplate.clear();
            req.spin.backend = req.backend;
            req.spin.mesh = req.mesh;
            req.spin.gif = !o->noGif;
        }
        // One --threads for the batch, whichever kind of job it runs.
        req.mesh.threads = req.spin.view.threads;
        runBatch(*cmd, *o);
    });
}

} // namespace vdbvox::cli
