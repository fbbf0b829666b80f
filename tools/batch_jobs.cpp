// batch_jobs.cpp — planning, running and recording batch jobs (host); see
// batch_jobs.h.  Shared by `vdbvox batch` and the Python runner.
#include "batch_jobs.h"

#include "cli_util.h"
#include "volume_output.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/stopwatch.h"
#include "vdbvox/image/image.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/volume/volume.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <new>

namespace vdbvox::cli {

namespace {

namespace fs = std::filesystem;

constexpr const char* kRecordSuffix = ".vdbvox-job";
constexpr int kMaxFrames = 100000;

// ---- JSON forms -----------------------------------------------------------

/// Reads the mesh-voxelization keys of a manifest line or request; false when `key` is not one.
bool readMeshKey(const std::string& key, const nlohmann::json& value, MeshVoxelizeOptions& mesh)
{
    if (key == "res") mesh.res = value.get<int>();
    else if (key == "voxel_size") mesh.voxelSize = value.get<double>();
    else if (key == "padding") mesh.padding = value.get<int>();
    else if (key == "solid")
        mesh.solid = value.is_boolean() ? (value.get<bool>() ? "auto" : "") : value.get<std::string>();
    else if (key == "thin") mesh.thin = value.get<bool>();
    else if (key == "store_normals") mesh.storeNormals = value.get<bool>();
    else if (key == "max_memory") mesh.maxMemory = value.get<std::string>();
    else return false;
    return true;
}

void checkMeshOptions(const MeshVoxelizeOptions& mesh)
{
    if (mesh.res < 1 || mesh.res > (1 << 16)) throw Error("\"res\" must be 1..65536");
    if (mesh.voxelSize < 0.0) throw Error("\"voxel_size\" must be positive");
    if (mesh.padding < 0 || mesh.padding > 64) throw Error("\"padding\" must be 0..64");
    if (!mesh.solid.empty() && mesh.solid != "auto" && mesh.solid != "exact" && mesh.solid != "winding")
        throw Error("\"solid\" must be true, false, \"auto\", \"exact\" or \"winding\"");
    if (mesh.thin && !mesh.solid.empty()) throw Error("\"thin\" and \"solid\" are different modes: choose one");
}

nlohmann::json meshJson(const MeshVoxelizeOptions& m)
{
    return {{"res", m.res},   {"voxel_size", m.voxelSize},       {"padding", m.padding},     {"solid", m.solid},
            {"thin", m.thin}, {"store_normals", m.storeNormals}, {"max_memory", m.maxMemory}};
}

nlohmann::json viewJson(const ViewOptions& v)
{
    return {{"size", v.size},
            {"fov", v.fov},
            {"camera", v.camera},
            {"look_at", v.lookAt},
            {"up", v.up},
            {"rotation", v.rotation},
            {"lights", v.lights},
            {"shadows", v.shadows},
            {"normals", v.normals},
            {"ortho", v.ortho},
            {"orbit", v.orbit},
            {"mode", v.mode},
            {"ambient", v.ambient},
            {"background", v.background},
            {"opacity_threshold", v.opacityThreshold},
            {"spp", v.spp},
            {"shadow_block", v.shadowBlock},
            {"acceleration", !v.noAcceleration},
            {"simd", v.simd}};
}

/// The view's keys take the CLI's value syntax: "size": "640x360", "camera": "0,1,3", "lights": ["0,4,0"].
ViewOptions viewFromJson(const nlohmann::json& j, ViewOptions v)
{
    if (!j.is_object()) throw Error("\"view\" must be an object");
    for (const auto& [key, value] : j.items()) {
        if (key == "size") v.size = value.get<std::string>();
        else if (key == "fov") v.fov = value.get<double>();
        else if (key == "camera") v.camera = value.get<std::string>();
        else if (key == "look_at") v.lookAt = value.get<std::string>();
        else if (key == "up") v.up = value.get<std::string>();
        else if (key == "rotation") v.rotation = value.get<std::string>();
        else if (key == "lights") v.lights = value.get<std::vector<std::string>>();
        else if (key == "shadows") v.shadows = value.get<bool>();
        else if (key == "normals") v.normals = value.get<std::string>();
        else if (key == "ortho") v.ortho = value.get<double>();
        else if (key == "orbit") v.orbit = value.get<double>();
        else if (key == "mode") v.mode = value.get<std::string>();
        else if (key == "ambient") v.ambient = value.get<double>();
        else if (key == "background") v.background = value.get<std::string>();
        else if (key == "opacity_threshold") v.opacityThreshold = value.get<double>();
        else if (key == "spp") v.spp = value.get<int>();
        else if (key == "shadow_block") v.shadowBlock = value.get<int>();
        else if (key == "acceleration") v.noAcceleration = !value.get<bool>();
        else if (key == "simd") v.simd = value.get<std::string>();
        else
            throw Error("\"view\": unknown key \"" + key +
                        "\" (known: size, fov, camera, look_at, up, rotation, lights, shadows, normals, ortho, "
                        "orbit, mode, ambient, background, opacity_threshold, spp, shadow_block, acceleration, simd)");
    }
    return v;
}

/// Runs `read`, turning JSON type errors into one sentence that begins with `where`.
template <class Read>
void readJson(const std::string& where, Read read)
{
    try {
        read();
    } catch (const nlohmann::json::exception& e) {
        throw Error(where + "a value has the wrong type (" + e.what() + ")");
    } catch (const UsageError& e) {
        throw UsageError(where + e.what());
    } catch (const Error& e) {
        throw Error(where + e.what());
    }
}

// ---- planning ---------------------------------------------------------------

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

BatchJob conversion(const BatchRequest& r, size_t index)
{
    BatchJob job;
    job.index = index;
    job.backend = r.backend;
    job.mesh = r.mesh;
    return job;
}

std::vector<BatchJob> jobsFromGlob(const BatchRequest& r)
{
    if (r.outputTemplate.empty()) throw UsageError("--glob needs --output TEMPLATE (e.g. 'out/{stem}.binvox')");
    // The folder before the first wildcard is where the walk starts.
    const size_t wild = r.glob.find_first_of("*?[");
    const size_t slash = wild == std::string::npos ? r.glob.rfind('/') : r.glob.rfind('/', wild);
    const std::string base = slash == std::string::npos ? "." : r.glob.substr(0, slash);
    std::vector<std::string> paths;
    std::error_code ec;
    if (fs::is_directory(base, ec)) {
        for (auto it = fs::recursive_directory_iterator(base, fs::directory_options::skip_permission_denied, ec);
             it != fs::recursive_directory_iterator(); it.increment(ec)) {
            if (ec) break;
            if (!it->is_regular_file(ec)) continue;
            std::string p = it->path().lexically_normal().string();
            if (base == "." && p.rfind("./", 0) == 0) p = p.substr(2);
            if (globMatch(r.glob, p)) paths.push_back(p);
        }
    }
    std::sort(paths.begin(), paths.end()); // the job order does not depend on the file system's
    if (paths.empty()) throw Error("--glob '" + r.glob + "' matches no file");
    std::vector<BatchJob> jobs;
    for (const std::string& p : paths) {
        BatchJob job = conversion(r, jobs.size());
        job.input = p;
        job.output = expandTemplate(r.outputTemplate, fs::path(p), job.index);
        jobs.push_back(std::move(job));
    }
    return jobs;
}

std::vector<BatchJob> jobsFromManifest(const BatchRequest& r)
{
    std::ifstream in(r.manifest);
    if (!in) throw FileError(r.manifest + ": cannot open the manifest", FileError::Kind::NotFound);
    // Relative paths in a manifest are relative to its folder, so it can move with the data.
    const fs::path folder = fs::path(r.manifest).parent_path();
    auto resolve = [&](const std::string& p) { return fs::path(p).is_absolute() ? p : (folder / p).string(); };
    std::vector<BatchJob> jobs;
    std::string line;
    for (size_t lineNo = 1; std::getline(in, line); ++lineNo) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::string where = detail::concat(r.manifest, ":", lineNo, ": ");
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(line);
        } catch (const nlohmann::json::exception& e) {
            throw Error(where + "not a JSON object (" + e.what() + ")");
        }
        if (!j.is_object()) throw Error(where + "expected a JSON object with \"input\" and \"output\"");
        BatchJob job = conversion(r, jobs.size());
        readJson(where, [&] {
            for (const auto& [key, value] : j.items()) {
                if (key == "input") job.input = resolve(value.get<std::string>());
                else if (key == "output") job.output = resolve(value.get<std::string>());
                else if (key == "backend") job.backend = value.get<std::string>();
                else if (!readMeshKey(key, value, job.mesh))
                    throw Error(
                        "unknown key \"" + key +
                        "\" (known: input, output, res, voxel_size, padding, solid, thin, store_normals, backend, "
                        "max_memory)");
            }
            if (job.input.empty() || job.output.empty()) throw Error("a job needs \"input\" and \"output\"");
            checkMeshOptions(job.mesh);
        });
        jobs.push_back(std::move(job));
    }
    if (jobs.empty()) throw Error(r.manifest + ": the manifest has no jobs");
    return jobs;
}

std::string framePath(const TurntableSpec& spin, int frame)
{
    char name[32];
    std::snprintf(name, sizeof name, "_%04d.", frame);
    return (fs::path(spin.outputDir) / (spin.prefix + name + spin.format)).string();
}

std::vector<BatchJob> jobsFromTurntable(const TurntableSpec& spin)
{
    if (spin.input.empty()) throw UsageError("a turntable needs its input (--turntable FILE)");
    if (spin.outputDir.empty()) throw UsageError("a turntable needs its frames folder (-o DIR)");
    if (spin.frames < 1 || spin.frames > kMaxFrames)
        throw UsageError(detail::concat("--frames must be 1..", kMaxFrames, ", got ", spin.frames));
    if (spin.fps < 1 || spin.fps > 100) throw UsageError(detail::concat("--fps must be 1..100, got ", spin.fps));
    if (spin.prefix.empty() || spin.prefix.find('/') != std::string::npos)
        throw UsageError("--prefix is a file name prefix without '/'");
    if (spin.device != "cpu" && spin.device != "cuda")
        throw UsageError("unknown --device '" + spin.device + "' (known: cpu, cuda)");
    checkMeshOptions(spin.mesh);
    requireInputFile(spin.input);
    std::error_code ec;
    fs::create_directories(spin.outputDir, ec);
    if (ec || !fs::is_directory(spin.outputDir, ec))
        throw Error(spin.outputDir + ": cannot create the frames folder" + (ec ? " (" + ec.message() + ")" : ""));
    Image::checkWritablePath(framePath(spin, 0));
    std::vector<BatchJob> jobs;
    for (int f = 0; f < spin.frames; ++f) {
        BatchJob job;
        job.kind = BatchJob::Kind::Frame;
        job.index = size_t(f);
        job.input = spin.input;
        job.output = framePath(spin, f);
        job.backend = spin.backend;
        job.mesh = spin.mesh;
        job.frame = f;
        job.view = spin.view;
        job.view.orbit = spin.view.orbit + 360.0 * double(f) / double(spin.frames);
        job.view.threads = 0;
        job.device = spin.device;
        jobs.push_back(std::move(job));
    }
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

// ---- running ----------------------------------------------------------------

/// The hash of a file's bytes, remembered per (path, size, modification
/// time): a turntable's frames hash their one input once.
std::string inputHash(const std::string& path)
{
    static std::mutex guard;
    static std::map<std::string, std::pair<std::string, std::string>> known; // path -> (stamp, hash)
    std::error_code ec;
    const std::string stamp =
        detail::concat(fs::file_size(path, ec), "@", fs::last_write_time(path, ec).time_since_epoch().count());
    {
        const std::lock_guard<std::mutex> lock(guard);
        const auto it = known.find(path);
        if (it != known.end() && it->second.first == stamp) return it->second.second;
    }
    const BinaryReader reader(path);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(checksum64(reader.data(), reader.size())));
    const std::lock_guard<std::mutex> lock(guard);
    known[path] = {stamp, hex};
    return hex;
}

nlohmann::json recordOf(const BatchJob& job, const std::string& hash)
{
    return {{"input", job.input}, {"input_hash", hash}, {"options", job.optionsText()}, {"vdbvox", "0.1.0"}};
}

bool alreadyDone(const BatchJob& job, const std::string& hash)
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

/// A turntable's volume, loaded once per process and shared by its frames
/// (const calls on a volume may run concurrently: volume.h).
std::shared_ptr<const Volume> turntableVolume(const BatchJob& job, int threads)
{
    static std::mutex guard;
    static std::string loadedKey;
    static std::shared_ptr<const Volume> loaded;
    const std::string key =
        detail::concat(job.input, "\n", inputHash(job.input), "\n", job.backend, "\n", meshJson(job.mesh).dump());
    const std::lock_guard<std::mutex> lock(guard); // the other frames wait for the one load
    if (loaded && loadedKey == key) return loaded;
    loaded.reset();
    Statistics stages;
    std::unique_ptr<Volume> volume;
    if (isMeshFile(job.input)) {
        MeshVoxelizeOptions mesh = job.mesh;
        mesh.threads = threads;
        volume = voxelizeMeshFile(
            job.input, mesh, BackendRegistry::global().require(job.backend.empty() ? "octree" : job.backend), stages);
    } else {
        volume = BackendRegistry::global().open(job.input);
        if (!job.backend.empty())
            if (auto converted = convertForOutput(*volume, BackendRegistry::global().require(job.backend),
                                                  memoryBudget(job.mesh.maxMemory), stages))
                volume = std::move(converted);
    }
    if (volume->activeVoxelCount() == 0) throw Error(job.input + ": the volume holds no voxels: nothing to render");
    loaded = std::move(volume);
    loadedKey = key;
    return loaded;
}

void prepareOutputFolder(const std::string& output)
{
    // Output folders are made as needed ({dir} templates mirror a tree of inputs).
    const fs::path folder = fs::path(output).parent_path();
    std::error_code made;
    if (!folder.empty()) fs::create_directories(folder, made);
    requireOutputFile(output);
}

/// Does the job; fills `line` with what it made.
void doJob(const BatchJob& job, int threads, nlohmann::ordered_json& line)
{
    requireInputFile(job.input);
    if (job.kind == BatchJob::Kind::Convert && isWritableMeshFile(job.output))
        throw UsageError(job.output + ": batch writes voxel files (.mxo .vdb .vxd .nvdb .binvox .vox); "
                                      "export meshes with vdbvox convert");
    prepareOutputFolder(job.output);
    const std::string hash = inputHash(job.input);
    if (alreadyDone(job, hash)) {
        line["status"] = "skipped";
        return;
    }
    if (job.kind == BatchJob::Kind::Convert) {
        const BackendEntry& target = outputBackend(job.output, job.backend);
        Statistics stages;
        MeshVoxelizeOptions mesh = job.mesh;
        mesh.threads = threads;
        std::unique_ptr<Volume> volume = isMeshFile(job.input) ? voxelizeMeshFile(job.input, mesh, target, stages)
                                                               : BackendRegistry::global().open(job.input);
        if (auto converted = convertForOutput(*volume, target, memoryBudget(job.mesh.maxMemory), stages))
            volume = std::move(converted);
        writeVolumeFile(*volume, target, job.output, stages); // a mapped .mxo checks itself before its commit
        line["voxels"] = volume->activeVoxelCount();
    } else {
        const std::shared_ptr<const Volume> volume = turntableVolume(job, threads);
        ViewOptions view = job.view;
        view.threads = threads;
        RenderTarget target;
        target.device = job.device;
        Statistics notes;
        const RenderResult r = renderVolume(*volume, view, target, notes);
        volume->requireSourceIntact();
        requireSomethingShown(r.image, view, notes, job.output); // a frame that shows nothing fails its job
        r.image.write(job.output);
        line["frame"] = job.frame;
        line["render_ms"] = r.renderMilliseconds;
    }
    writeJsonFile(job.output + kRecordSuffix, recordOf(job, hash));
}

} // namespace

std::string BatchJob::optionsText() const
{
    if (kind == Kind::Convert)
        return detail::concat("res=", mesh.res, ";voxel_size=", mesh.voxelSize, ";padding=", mesh.padding,
                              ";solid=", mesh.solid, ";thin=", mesh.thin, ";normals=", mesh.storeNormals,
                              ";backend=", backend);
    nlohmann::json load = meshJson(mesh);
    load.erase("max_memory"); // a budget does not change the pixels
    return detail::concat("frame=", frame, ";backend=", backend, ";device=", device, ";load=", load.dump(),
                          ";view=", viewJson(view).dump());
}

uint64_t BatchJob::key() const
{
    const std::string text = input + "\n" + output + "\n" + optionsText();
    return checksum64(text.data(), text.size());
}

std::vector<BatchJob> planBatch(const BatchRequest& r)
{
    const int sources = int(!r.manifest.empty()) + int(!r.glob.empty()) + int(r.turntable);
    if (sources != 1)
        throw UsageError("give one of --manifest FILE, --glob PATTERN (with --output) or --turntable FILE");
    if (!r.manifest.empty() && !r.outputTemplate.empty())
        throw UsageError("--output is the template for --glob; a manifest names each job's output");
    if (r.mesh.thin && !r.mesh.solid.empty()) throw UsageError("--thin and --solid are different modes: choose one");
    const auto [shard, shards] = r.shard.empty() ? std::pair<uint64_t, uint64_t>{0, 1} : parseShard(r.shard);
    std::vector<BatchJob> all = r.turntable          ? jobsFromTurntable(r.spin)
                                : r.manifest.empty() ? jobsFromGlob(r)
                                                     : jobsFromManifest(r);
    std::vector<BatchJob> jobs;
    for (BatchJob& j : all)
        if (shards == 1 || j.key() % shards == shard) jobs.push_back(std::move(j));
    // Two jobs must not write one file.
    std::vector<std::string> outputs;
    for (const BatchJob& j : jobs) outputs.push_back(fs::absolute(j.output).lexically_normal().string());
    std::sort(outputs.begin(), outputs.end());
    if (const auto dup = std::adjacent_find(outputs.begin(), outputs.end()); dup != outputs.end())
        throw UsageError("two jobs write " + *dup + ": give each job its own output (e.g. '{dir}/{stem}')");
    return jobs;
}

nlohmann::ordered_json runBatchJob(const BatchJob& job, int threads)
{
    nlohmann::ordered_json line{{"index", job.index}, {"status", "ok"}, {"input", job.input}, {"output", job.output}};
    auto fail = [&](const std::string& error, bool retryable) {
        line["status"] = "failed";
        line["error"] = error;
        line["retryable"] = retryable;
    };
    Stopwatch sw;
    try {
        doJob(job, std::max(1, threads), line);
        std::error_code ec;
        line["bytes"] = uint64_t(fs::file_size(job.output, ec));
    } catch (const Interrupted& e) {
        fail(e.what(), true);
    } catch (const MemoryLimitError& e) {
        fail(e.what(), true);
    } catch (const std::bad_alloc&) {
        fail(job.input + ": out of memory", true);
    } catch (const std::exception& e) {
        fail(e.what(), false);
    }
    line["ms"] = sw.milliseconds();
    return line;
}

bool lineFailed(const nlohmann::ordered_json& line)
{
    return line.value("status", "") == "failed";
}
bool lineRetryable(const nlohmann::ordered_json& line)
{
    return lineFailed(line) && line.value("retryable", false);
}

bool wantsTurntableGif(const BatchRequest& request)
{
    return request.turntable && request.spin.gif && request.shard.empty();
}

std::string assembleTurntableGif(const TurntableSpec& spin)
{
    const std::string path = (fs::path(spin.outputDir) / (spin.prefix + ".gif")).string();
    std::unique_ptr<AnimatedGifWriter> gif;
    for (int f = 0; f < spin.frames; ++f) {
        const Image frame = Image::read(framePath(spin, f));
        if (!gif) gif = std::make_unique<AnimatedGifWriter>(path, frame.width(), frame.height(), spin.fps);
        gif->add(frame);
    }
    gif->finish();
    return path;
}

BatchRequest requestFromJson(const nlohmann::json& j)
{
    BatchRequest r;
    if (!j.is_object()) throw UsageError("a batch request is a JSON object");
    readJson("", [&] {
        for (const auto& [key, value] : j.items()) {
            if (key == "manifest") r.manifest = value.get<std::string>();
            else if (key == "glob") r.glob = value.get<std::string>();
            else if (key == "output") r.outputTemplate = value.get<std::string>();
            else if (key == "backend") r.backend = value.get<std::string>();
            else if (key == "shard") r.shard = value.is_null() ? "" : value.get<std::string>();
            else if (key == "turntable") {
                r.turntable = true;
                TurntableSpec& s = r.spin;
                for (const auto& [k, v] : value.items()) {
                    if (k == "input") s.input = v.get<std::string>();
                    else if (k == "output_dir") s.outputDir = v.get<std::string>();
                    else if (k == "prefix") s.prefix = v.get<std::string>();
                    else if (k == "format") s.format = v.get<std::string>();
                    else if (k == "frames") s.frames = v.get<int>();
                    else if (k == "fps") s.fps = v.get<int>();
                    else if (k == "gif") s.gif = v.get<bool>();
                    else if (k == "backend") s.backend = v.get<std::string>();
                    else if (k == "device") s.device = v.get<std::string>();
                    else if (k == "view") s.view = viewFromJson(v, s.view);
                    else if (!readMeshKey(k, v, s.mesh))
                        throw UsageError(
                            "\"turntable\": unknown key \"" + k +
                            "\" (known: input, output_dir, prefix, format, frames, fps, gif, backend, "
                            "device, view, res, voxel_size, padding, solid, thin, store_normals, max_memory)");
                }
            } else if (!readMeshKey(key, value, r.mesh))
                throw UsageError("unknown key \"" + key +
                                 "\" (known: manifest, glob, output, turntable, shard, backend, res, voxel_size, "
                                 "padding, solid, thin, store_normals, max_memory)");
        }
        checkMeshOptions(r.mesh);
    });
    return r;
}

nlohmann::json toJson(const BatchJob& job)
{
    nlohmann::json j{{"kind", job.kind == BatchJob::Kind::Convert ? "convert" : "frame"},
                     {"index", job.index},
                     {"input", job.input},
                     {"output", job.output},
                     {"backend", job.backend},
                     {"mesh", meshJson(job.mesh)}};
    if (job.kind == BatchJob::Kind::Frame) {
        j["frame"] = job.frame;
        j["view"] = viewJson(job.view);
        j["device"] = job.device;
    }
    j["key"] = job.key(); // for the runner's own sharding and bookkeeping; ignored when read back
    return j;
}

BatchJob jobFromJson(const nlohmann::json& j)
{
    BatchJob job;
    readJson("a batch job: ", [&] {
        const std::string kind = j.at("kind").get<std::string>();
        if (kind != "convert" && kind != "frame") throw Error("\"kind\" must be \"convert\" or \"frame\"");
        job.kind = kind == "convert" ? BatchJob::Kind::Convert : BatchJob::Kind::Frame;
        job.index = j.at("index").get<size_t>();
        job.input = j.at("input").get<std::string>();
        job.output = j.at("output").get<std::string>();
        job.backend = j.value("backend", std::string());
        if (j.contains("mesh"))
            for (const auto& [key, value] : j.at("mesh").items())
                if (!readMeshKey(key, value, job.mesh)) throw Error("\"mesh\": unknown key \"" + key + "\"");
        checkMeshOptions(job.mesh);
        if (job.kind == BatchJob::Kind::Frame) {
            job.frame = j.at("frame").get<int>();
            job.view = viewFromJson(j.at("view"), job.view);
            job.device = j.value("device", std::string("cpu"));
        }
    });
    return job;
}

} // namespace vdbvox::cli
