// cmd_batch.cpp — `vdbvox batch`: many conversions in one process, from a
// JSON Lines manifest or a glob, with N jobs at once, skipping what an
// earlier run finished, one slice of the jobs per --shard, and one JSON line
// per job on stdout.  Runs on: host.
//
// Each job is what `vdbvox convert IN OUT` does with the job's options (the
// same front-end calls, so the same bytes).  Resuming: a finished job leaves,
// beside its output (written atomically), OUTPUT.vdbvox-job: the hash of the
// input's bytes and the job's options.  A rerun skips a job whose output and
// record exist and match; a batch killed mid-way leaves no partial output
// (at worst an output without its record, which is recomputed).
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "mesh_input.h"
#include "volume_output.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/progress.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/base/system.h"
#include "vdbvox/mesh/mesh_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <mutex>
#include <new>
#include <thread>

namespace vdbvox::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kRecordSuffix = ".vdbvox-job";
constexpr int kExitSomeFailed = 3;    ///< a job failed for good (bad input): rerunning will not help
constexpr int kExitSomeRetryable = 4; ///< a job failed for a reason a rerun may not meet (memory, Ctrl-C)

struct BatchOptions {
    std::string manifest;
    std::string glob;
    std::string outputTemplate;
    std::string backend;
    MeshVoxelizeOptions mesh;
    int jobs = 1;
    std::string shard;
    bool failFast = false;
    bool force = false;
};

struct Job {
    size_t index = 0;
    std::string input, output, backend;
    MeshVoxelizeOptions mesh;
    /// The options as canonical text: part of the record and of the shard key.
    std::string optionsText() const
    {
        return detail::concat("res=", mesh.res, ";voxel_size=", mesh.voxelSize, ";padding=", mesh.padding,
                              ";solid=", mesh.solid, ";thin=", mesh.thin, ";backend=", backend);
    }
    uint64_t key() const
    {
        const std::string text = input + "\n" + output + "\n" + optionsText();
        return checksum64(text.data(), text.size());
    }
};

/// '**' matches any run of folders (none included), '*' and '?' stay within one.
bool globMatch(const std::string& pattern, const std::string& path)
{
    const size_t star = pattern.find("**/");
    if (star == std::string::npos) return fnmatch(pattern.c_str(), path.c_str(), FNM_PATHNAME) == 0;
    const std::string head = pattern.substr(0, star), tail = pattern.substr(star + 3);
    if (path.compare(0, head.size(), head) != 0) return false;
    for (size_t at = head.size();; ++at) {
        if (globMatch(tail, path.substr(at))) return true;
        at = path.find('/', at);
        if (at == std::string::npos) return false;
    }
}

std::string expandTemplate(const std::string& pattern, const fs::path& input, size_t index)
{
    std::string out = pattern;
    auto replace = [&](const std::string& key, const std::string& value) {
        for (size_t at = out.find(key); at != std::string::npos; at = out.find(key, at + value.size()))
            out.replace(at, key.size(), value);
    };
    replace("{stem}", input.stem().string());
    replace("{name}", input.filename().string());
    replace("{dir}", input.parent_path().empty() ? std::string(".") : input.parent_path().string());
    replace("{index}", std::to_string(index));
    if (out.find('{') != std::string::npos)
        throw UsageError("--output: unknown placeholder in '" + pattern + "' (known: {stem} {name} {dir} {index})");
    return out;
}

std::vector<Job> jobsFromGlob(const BatchOptions& o)
{
    if (o.outputTemplate.empty()) throw UsageError("--glob needs --output TEMPLATE (e.g. 'out/{stem}.binvox')");
    // The folder before the first wildcard is where the walk starts.
    const size_t wild = o.glob.find_first_of("*?[");
    const size_t slash = wild == std::string::npos ? o.glob.rfind('/') : o.glob.rfind('/', wild);
    const std::string base = slash == std::string::npos ? "." : o.glob.substr(0, slash);
    std::vector<std::string> paths;
    std::error_code ec;
    if (fs::is_directory(base, ec)) {
        for (auto it = fs::recursive_directory_iterator(base, fs::directory_options::skip_permission_denied, ec);
             it != fs::recursive_directory_iterator(); it.increment(ec)) {
            if (ec) break;
            if (!it->is_regular_file(ec)) continue;
            std::string p = it->path().lexically_normal().string();
            if (base == "." && p.rfind("./", 0) == 0) p = p.substr(2);
            if (globMatch(o.glob, p)) paths.push_back(p);
        }
    }
    std::sort(paths.begin(), paths.end()); // the job order does not depend on the file system's
    if (paths.empty()) throw Error("--glob '" + o.glob + "' matches no file");
    std::vector<Job> jobs;
    for (const std::string& p : paths) {
        Job j;
        j.index = jobs.size();
        j.input = p;
        j.output = expandTemplate(o.outputTemplate, fs::path(p), j.index);
        j.backend = o.backend;
        j.mesh = o.mesh;
        jobs.push_back(std::move(j));
    }
    return jobs;
}

std::vector<Job> jobsFromManifest(const BatchOptions& o)
{
    std::ifstream in(o.manifest);
    if (!in) throw FileError(o.manifest + ": cannot open the manifest", FileError::Kind::NotFound);
    // Relative paths in a manifest are relative to its folder, so it can move with the data.
    const fs::path folder = fs::path(o.manifest).parent_path();
    auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (folder / p).string(); };
    std::vector<Job> jobs;
    std::string line;
    for (size_t lineNo = 1; std::getline(in, line); ++lineNo) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::string where = detail::concat(o.manifest, ":", lineNo, ": ");
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(line);
        } catch (const nlohmann::json::exception& e) {
            throw Error(where + "not a JSON object (" + e.what() + ")");
        }
        if (!j.is_object()) throw Error(where + "expected a JSON object with \"input\" and \"output\"");
        Job job;
        job.index = jobs.size();
        job.mesh = o.mesh;
        job.backend = o.backend;
        try {
            for (const auto& [key, value] : j.items()) {
                if (key == "input") job.input = resolve(value.get<std::string>());
                else if (key == "output") job.output = resolve(value.get<std::string>());
                else if (key == "res") job.mesh.res = value.get<int>();
                else if (key == "voxel_size") job.mesh.voxelSize = value.get<double>();
                else if (key == "padding") job.mesh.padding = value.get<int>();
                else if (key == "solid")
                    job.mesh.solid = value.is_boolean() ? (value.get<bool>() ? "auto" : "") : value.get<std::string>();
                else if (key == "thin") job.mesh.thin = value.get<bool>();
                else if (key == "backend") job.backend = value.get<std::string>();
                else
                    throw Error("unknown key \"" + key +
                                "\" (known: input, output, res, voxel_size, padding, solid, thin, backend)");
            }
        } catch (const nlohmann::json::exception& e) {
            throw Error(where + "a value has the wrong type (" + e.what() + ")");
        } catch (const Error& e) {
            throw Error(where + e.what());
        }
        if (job.input.empty() || job.output.empty()) throw Error(where + "a job needs \"input\" and \"output\"");
        if (job.mesh.res < 1 || job.mesh.res > (1 << 16)) throw Error(where + "\"res\" must be 1..65536");
        if (!job.mesh.solid.empty() && job.mesh.solid != "auto" && job.mesh.solid != "exact" &&
            job.mesh.solid != "winding")
            throw Error(where + "\"solid\" must be true, false, \"auto\", \"exact\" or \"winding\"");
        jobs.push_back(std::move(job));
    }
    if (jobs.empty()) throw Error(o.manifest + ": the manifest has no jobs");
    return jobs;
}

/// "i/N" -> (i, N) with 0 <= i < N.
std::pair<uint64_t, uint64_t> parseShard(const std::string& text)
{
    const size_t slash = text.find('/');
    try {
        size_t a = 0, b = 0;
        const std::string lhs = text.substr(0, slash), rhs = slash == std::string::npos ? "" : text.substr(slash + 1);
        const long i = std::stol(lhs, &a), n = std::stol(rhs, &b);
        if (a == lhs.size() && b == rhs.size() && n >= 1 && i >= 0 && i < n) return {uint64_t(i), uint64_t(n)};
    } catch (const std::exception&) {}
    throw UsageError("--shard: expected i/N with 0 <= i < N (e.g. 0/4), got '" + text + "'");
}

std::string inputHash(const std::string& path)
{
    const BinaryReader reader(path);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(checksum64(reader.data(), reader.size())));
    return hex;
}

nlohmann::json recordOf(const Job& job, const std::string& hash)
{
    return {{"input", job.input}, {"input_hash", hash}, {"options", job.optionsText()}, {"vdbvox", "0.1.0"}};
}

bool alreadyDone(const Job& job, const std::string& hash)
{
    std::error_code ec;
    if (!fs::exists(job.output, ec)) return false;
    std::ifstream in(job.output + kRecordSuffix);
    if (!in) return false;
    try {
        return nlohmann::json::parse(in) == recordOf(job, hash);
    } catch (const nlohmann::json::exception&) {
        return false; // a damaged record: do the job again
    }
}

struct Outcome {
    std::string status = "ok"; ///< ok, skipped, failed
    bool retryable = false;
    std::string error;
    double ms = 0.0;
    uint64_t voxels = 0;
    uint64_t bytes = 0;
};

Outcome runJob(const Job& job, int threadsPerJob)
{
    Outcome r;
    Stopwatch sw;
    try {
        requireInputFile(job.input);
        if (isWritableMeshFile(job.output))
            throw UsageError(job.output + ": batch writes voxel files (.mxo .vdb .vxd .nvdb .binvox .vox); "
                                          "export meshes with vdbvox convert");
        // Output folders are made as needed ({dir} templates mirror a tree of inputs).
        const fs::path folder = fs::path(job.output).parent_path();
        std::error_code made;
        if (!folder.empty()) fs::create_directories(folder, made);
        requireOutputFile(job.output);
        const std::string hash = inputHash(job.input);
        if (alreadyDone(job, hash)) {
            r.status = "skipped";
        } else {
            const BackendEntry& target = outputBackend(job.output, job.backend);
            Statistics stages;
            MeshVoxelizeOptions mesh = job.mesh;
            mesh.threads = threadsPerJob;
            std::unique_ptr<Volume> volume = isMeshFile(job.input) ? voxelizeMeshFile(job.input, mesh, target, stages)
                                                                   : BackendRegistry::global().open(job.input);
            if (auto converted = convertForOutput(*volume, target, memoryBudget(job.mesh.maxMemory), stages))
                volume = std::move(converted);
            writeVolumeFile(*volume, target, job.output, stages);
            writeJsonFile(job.output + kRecordSuffix, recordOf(job, hash));
            r.voxels = volume->activeVoxelCount();
        }
        std::error_code ec;
        r.bytes = uint64_t(fs::file_size(job.output, ec));
    } catch (const Interrupted& e) {
        r = Outcome{"failed", true, e.what()};
    } catch (const MemoryLimitError& e) {
        r = Outcome{"failed", true, e.what()};
    } catch (const std::bad_alloc&) {
        r = Outcome{"failed", true, job.input + ": out of memory"};
    } catch (const std::exception& e) {
        r = Outcome{"failed", false, e.what()};
    }
    r.ms = sw.milliseconds();
    return r;
}

void runBatch(const CLI::App& cmd, const BatchOptions& o)
{
    checkFlags(cmd, 0u, "running a batch");
    if (o.manifest.empty() == o.glob.empty()) throw UsageError("give --manifest FILE or --glob PATTERN (one of them)");
    if (!o.manifest.empty() && !o.outputTemplate.empty())
        throw UsageError("--output is the template for --glob; a manifest names each job's output");
    if (o.mesh.thin && !o.mesh.solid.empty()) throw UsageError("--thin and --solid are different modes: choose one");
    const auto [shard, shards] = o.shard.empty() ? std::pair<uint64_t, uint64_t>{0, 1} : parseShard(o.shard);
    std::vector<Job> all = o.manifest.empty() ? jobsFromGlob(o) : jobsFromManifest(o);
    std::vector<Job> jobs;
    if (shards > 1) {
        for (Job& j : all)
            if (j.key() % shards == shard) jobs.push_back(std::move(j));
    } else {
        jobs = std::move(all);
    }
    // Two jobs must not write one file.
    std::vector<std::string> outputs;
    for (const Job& j : jobs) outputs.push_back(fs::absolute(j.output).lexically_normal().string());
    std::sort(outputs.begin(), outputs.end());
    if (const auto dup = std::adjacent_find(outputs.begin(), outputs.end()); dup != outputs.end())
        throw UsageError("two jobs write " + *dup + ": give each job its own output (e.g. '{dir}/{stem}')");

    const int workers = std::max(1, std::min<int>(o.jobs, int(jobs.size())));
    // Each job's own threads, so that N jobs do not oversubscribe the cores.
    const int threadsPerJob = std::max(1, (o.mesh.threads > 0 ? o.mesh.threads : hardwareThreads()) / workers);
    std::atomic<size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex printing;
    size_t ok = 0, skipped = 0, failed = 0, retryable = 0;
    Stopwatch total;
    Progress progress("batch", jobs.size());
    auto worker = [&] {
        const Progress::QuietScope quiet; // one bar: the batch's
        for (size_t i; !stop && (i = next.fetch_add(1)) < jobs.size();) {
            const Job& job = jobs[i];
            const Outcome r = runJob(job, threadsPerJob);
            nlohmann::ordered_json line{
                {"index", job.index}, {"status", r.status}, {"input", job.input}, {"output", job.output}, {"ms", r.ms}};
            if (r.status == "failed") {
                line["error"] = r.error;
                line["retryable"] = r.retryable;
            } else {
                line["bytes"] = r.bytes;
                if (r.status == "ok") line["voxels"] = r.voxels;
            }
            {
                const std::lock_guard<std::mutex> lock(printing);
                std::fprintf(stdout, "%s\n", line.dump().c_str());
                std::fflush(stdout);
                (r.status == "ok" ? ok : r.status == "skipped" ? skipped : failed)++;
                if (r.status == "failed" && r.retryable) ++retryable;
            }
            if ((r.status == "failed" && o.failFast) || interruptRequested()) stop = true;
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
    const nlohmann::ordered_json summary{
        {"summary", true},           {"jobs", jobs.size()}, {"ok", ok},
        {"skipped", skipped},        {"failed", failed},    {"retryable", retryable},
        {"not_run", notRun},         {"workers", workers},  {"threads_per_job", threadsPerJob},
        {"ms", total.milliseconds()}};
    std::fprintf(stdout, "%s\n", summary.dump().c_str());
    std::fflush(stdout);
    if (interruptRequested())
        throw Interrupted(detail::concat("interrupted: ", ok + skipped, " of ", jobs.size(),
                                         " jobs done; run the same command again to finish"));
    if (failed > 0) {
        std::fprintf(stderr, "vdbvox: error: %zu of %zu jobs failed%s (their lines on stdout say why)\n", failed,
                     jobs.size(), retryable == failed ? ", each for a reason a rerun may not meet" : "");
        throw ExitStatus{retryable == failed ? kExitSomeRetryable : kExitSomeFailed};
    }
}

} // namespace

void addBatchCommand(CLI::App& app)
{
    auto o = std::make_shared<BatchOptions>();
    CLI::App* cmd = app.add_subcommand(
        "batch", "convert many files in one run: a JSON Lines manifest or a glob, --jobs at once, resumable "
                 "(finished jobs are skipped), --shard i/N for clusters; one JSON line per job on stdout");
    cmd->add_option("--manifest", o->manifest,
                    "JSON Lines, one job per line: {\"input\": ..., \"output\": ..., and any of res, voxel_size, "
                    "padding, solid, thin, backend}; relative paths are relative to the manifest's folder");
    cmd->add_option("--glob", o->glob, "input files, e.g. 'meshes/**/*.obj' (** spans folders); quote it");
    cmd->add_option("--output", o->outputTemplate,
                    "with --glob: the output of each input, with {stem} {name} {dir} {index}, e.g. "
                    "'out/{stem}.binvox'");
    cmd->add_option("--backend", o->backend, "the backend of every output (default: from each output's extension)");
    cmd->add_option("--res", o->mesh.res, "mesh inputs: voxels along the longest axis, padding included (default 256)");
    cmd->add_option("--voxel-size", o->mesh.voxelSize, "mesh inputs: voxel edge in mesh units (instead of --res)");
    cmd->add_option("--padding", o->mesh.padding, "mesh inputs: empty voxels on every side (default 1)");
    cmd->add_option("--solid", o->mesh.solid, "mesh inputs: fill the inside (auto, exact, winding; as convert)")
        ->expected(0, 1)
        ->default_str("auto")
        ->check(CLI::IsMember({"auto", "exact", "winding"}));
    cmd->add_flag("--thin", o->mesh.thin, "mesh inputs: the thin 6-separating surface");
    cmd->add_option("--jobs", o->jobs, "jobs at once (default 1); each gets cores / jobs threads");
    cmd->add_option("--threads", o->mesh.threads, "threads for the whole batch (default: all cores)");
    cmd->add_option("--shard", o->shard,
                    "run only slice i of N (i/N, 0-based; a job's slice follows from its input, output and "
                    "options, so it does not change when the manifest is reordered)");
    cmd->add_flag("--fail-fast", o->failFast, "stop starting jobs after the first failure");
    addMemoryOption(*cmd, o->mesh.maxMemory);
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag :
         {"--manifest", "--glob", "--output", "--backend", "--solid", "--thin", "--shard", "--fail-fast"})
        rules.always(flag);
    rules.always("--res").range(1, 1 << 16);
    rules.always("--voxel-size").atLeast(0.0, true);
    rules.always("--padding").range(0, 64);
    rules.always("--jobs").range(1, 1024);
    rules.always("--threads").atLeast(0).meaning("0 = every core");
    cmd->callback([cmd, o] { runBatch(*cmd, *o); });
}

} // namespace vdbvox::cli
