// py_batch.cpp — the C++ half of vdbvox.batch: planning a batch and running
// one of its jobs, through the same code as `vdbvox batch` (tools/
// batch_jobs.h), so the records, the skips, the shards and the JSON lines are
// the CLI's.  Jobs cross as JSON text: that is what a Ray task ships to a
// worker anyway, and it keeps this boundary to three functions.  The
// scheduling (a thread pool, or Ray tasks with their retries) is Python's:
// python/vdbvox/batch.py.  Runs on: host.
#include "bindings.h"

#include "batch_jobs.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"

#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

namespace vdbvox::python {

namespace {

nlohmann::json parseJson(const std::string& text, const char* what)
{
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw UsageError(std::string(what) + ": not JSON (" + e.what() + ")");
    }
}

std::vector<std::string> plan(const std::string& requestText)
{
    const cli::BatchRequest request = cli::requestFromJson(parseJson(requestText, "batch request"));
    const std::vector<cli::BatchJob> jobs = runReleased(0, [&] { return cli::planBatch(request); });
    std::vector<std::string> out;
    out.reserve(jobs.size());
    for (const cli::BatchJob& job : jobs) out.push_back(cli::toJson(job).dump());
    return out;
}

std::string runJob(const std::string& jobText, int threads)
{
    const cli::BatchJob job = cli::jobFromJson(parseJson(jobText, "batch job"));
    // No process-wide thread limit: jobs run side by side, each bounded by `threads`.
    return runReleased(0, [&] {
        const nlohmann::ordered_json line = cli::runBatchJob(job, threads);
        // The job unwound on Ctrl-C; the caller stops too (KeyboardInterrupt).
        if (interruptRequested()) throw Interrupted("interrupted: run the same batch again to finish it");
        return line.dump();
    });
}

std::string gif(const std::string& requestText)
{
    const cli::BatchRequest request = cli::requestFromJson(parseJson(requestText, "batch request"));
    if (!request.turntable) throw UsageError("a GIF is made from a turntable request");
    return runReleased(0, [&] { return cli::assembleTurntableGif(request.spin); });
}

} // namespace

void bindBatch(nb::module_& m)
{
    m.def("_batch_plan", &plan, nb::arg("request"),
          "The jobs of a batch request (JSON text: manifest | glob + output | turntable, shard, defaults) as JSON "
          "texts, in order, sharded; used by vdbvox.batch.");
    m.def("_batch_run", &runJob, nb::arg("job"), nb::arg("threads") = 1,
          "Runs one planned job (skipped when its record says it is done) and returns its JSON line as text; a "
          "job's own failure is in the line, never raised.  Used by vdbvox.batch.");
    m.def("_batch_gif", &gif, nb::arg("request"),
          "Assembles a turntable request's GIF from its frames on disk, in order; returns its path.");
}

} // namespace vdbvox::python
