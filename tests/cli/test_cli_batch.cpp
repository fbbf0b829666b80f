// test_cli_batch.cpp — `vdbvox batch`: the same bytes as one convert per file,
// bad inputs failing alone, shards that cover every job once, and a killed
// batch resumed without redoing finished jobs.  Runs the real binary (host).
#include "cli/cli_runner.h"
#include "test_util.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace vdbvox::test;
namespace fs = std::filesystem;

namespace {

/// The JSON lines of a batch's output (stderr lines are skipped).
std::vector<nlohmann::json> jsonLines(const std::string& output)
{
    std::vector<nlohmann::json> out;
    std::istringstream in(output);
    for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
    return out;
}

/// `count` mesh files spread evenly over the shared data's sorted list, so
/// every collection is in (Thingi10K's problem meshes too); fewer when absent.
std::vector<fs::path> sharedMeshes(size_t count)
{
    std::vector<fs::path> out;
    const fs::path root = fs::path(VDBVOX_SHARED_DATA_DIR) / "meshes";
    std::error_code ec;
    if (!fs::is_directory(root, ec)) return out;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl") &&
            fs::file_size(e.path()) < 8'000'000)
            out.push_back(e.path());
    }
    std::sort(out.begin(), out.end());
    if (out.size() <= count) return out;
    std::vector<fs::path> spread;
    for (size_t i = 0; i < count; ++i) spread.push_back(out[i * out.size() / count]);
    return spread;
}

} // namespace

TEST(CliBatch, EqualsOneConvertPerFileAndBadInputsFailAlone)
{
    const std::vector<fs::path> meshes = sharedMeshes(50);
    if (meshes.size() < 50) GTEST_SKIP() << "needs 50 meshes in " VDBVOX_SHARED_DATA_DIR "/meshes";
    TempDir dir;
    std::ofstream manifest(dir.file("jobs.jsonl"));
    for (size_t i = 0; i < meshes.size(); ++i)
        manifest << nlohmann::json{{"input", meshes[i].string()},
                                   {"output", "out/" + std::to_string(i) + ".binvox"},
                                   {"res", 32}}
                        .dump()
                 << "\n";
    manifest.close();
    const RunResult batch = runTool("batch --manifest jobs.jsonl --jobs 2", dir);
    const auto lines = jsonLines(batch.output);
    ASSERT_EQ(lines.size(), meshes.size() + 1) << batch.output;
    const nlohmann::json& summary = lines.back();
    EXPECT_TRUE(summary["summary"].get<bool>());
    EXPECT_EQ(summary["jobs"], meshes.size());
    size_t ok = 0, failed = 0;
    for (size_t k = 0; k + 1 < lines.size(); ++k) {
        const nlohmann::json& line = lines[k];
        const size_t i = line["index"];
        const std::string expected = dir.file("expected.binvox");
        fs::remove(expected);
        const RunResult convert = runTool("convert \"" + meshes[i].string() + "\" expected.binvox --res 32", dir);
        if (line["status"] == "ok") {
            ++ok;
            ASSERT_EQ(convert.exitCode, 0) << meshes[i] << ": batch succeeded, convert failed:\n" << convert.output;
            EXPECT_EQ(readFile(dir.file("out/" + std::to_string(i) + ".binvox")), readFile(expected)) << meshes[i];
        } else {
            ++failed;
            EXPECT_EQ(line["status"], "failed");
            EXPECT_NE(convert.exitCode, 0) << meshes[i] << ": batch failed (" << line["error"] << "), convert did not";
            const std::string error = line["error"];
            EXPECT_FALSE(error.empty());
            EXPECT_NE(convert.output.find(error), std::string::npos)
                << "batch: " << error << "\nconvert: " << convert.output;
            EXPECT_FALSE(fs::exists(dir.file("out/" + std::to_string(i) + ".binvox")));
        }
    }
    EXPECT_EQ(summary["ok"], ok);
    EXPECT_EQ(summary["failed"], failed);
    EXPECT_GT(ok, 40u);
    EXPECT_EQ(batch.exitCode, failed ? 3 : 0) << batch.output;

    // A rerun skips every finished job and redoes only the failed ones.
    const auto again = jsonLines(runTool("batch --manifest jobs.jsonl --jobs 2", dir).output);
    ASSERT_FALSE(again.empty());
    EXPECT_EQ(again.back()["skipped"], ok);
    EXPECT_EQ(again.back()["ok"], 0);
    EXPECT_EQ(again.back()["failed"], failed);
}

TEST(CliBatch, ShardsCoverEveryJobExactlyOnce)
{
    TempDir dir;
    fs::create_directories(dir.file("in/a/b"));
    std::vector<std::string> inputs;
    for (int i = 0; i < 12; ++i) {
        const std::string name = (i % 2 ? "in/a/" : "in/a/b/") + std::string("s") + std::to_string(i) + ".obj";
        writeSphereObj(dir.file(name));
        inputs.push_back(name);
    }
    std::multiset<std::string> seen;
    for (int shard = 0; shard < 3; ++shard) {
        const RunResult r = runTool("batch --glob 'in/**/*.obj' --output 'out/{dir}/{stem}.mxo' --res 16 --shard " +
                                        std::to_string(shard) + "/3",
                                    dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        for (const auto& line : jsonLines(r.output))
            if (!line.contains("summary")) {
                EXPECT_EQ(line["status"], "ok");
                seen.insert(line["input"].get<std::string>());
            }
    }
    EXPECT_EQ(seen.size(), inputs.size());
    for (const std::string& in : inputs) EXPECT_EQ(seen.count(in), 1u) << in;
    EXPECT_TRUE(fs::exists(dir.file("out/in/a/b/s0.mxo")));
    // The same slice whatever the order of the jobs: the key is the job, not its line.
    std::ofstream forward(dir.file("f.jsonl")), backward(dir.file("b.jsonl"));
    for (size_t i = 0; i < inputs.size(); ++i) {
        forward << nlohmann::json{{"input", inputs[i]}, {"output", "m/" + std::to_string(i) + ".vxd"}}.dump() << "\n";
        const size_t j = inputs.size() - 1 - i;
        backward << nlohmann::json{{"input", inputs[j]}, {"output", "m/" + std::to_string(j) + ".vxd"}}.dump() << "\n";
    }
    forward.close();
    backward.close();
    std::set<std::string> a, b;
    for (const auto& line : jsonLines(runTool("batch --manifest f.jsonl --res 8 --shard 1/3", dir).output))
        if (!line.contains("summary")) a.insert(line["output"].get<std::string>());
    fs::remove_all(dir.file("m"));
    for (const auto& line : jsonLines(runTool("batch --manifest b.jsonl --res 8 --shard 1/3", dir).output))
        if (!line.contains("summary")) b.insert(line["output"].get<std::string>());
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b);
}

#if !defined(_WIN32)
TEST(CliBatch, AKilledBatchResumesWithoutRedoingFinishedJobs)
{
    TempDir dir;
    for (int i = 0; i < 24; ++i) writeSphereObj(dir.file("s" + std::to_string(i) + ".obj"));
    const std::vector<std::string> args{"batch", "--glob", "*.obj",  "--output", "out/{stem}.mxo",
                                        "--res", "160",    "--jobs", "1",        "--solid"};
    const pid_t pid = spawnTool(args, dir);
    // Kill it once a few jobs are done and more remain.
    size_t done = 0;
    for (int wait = 0; wait < 600 && done < 3; ++wait) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        done = 0;
        std::error_code ec;
        if (fs::is_directory(dir.file("out"), ec))
            for (const auto& e : fs::directory_iterator(dir.file("out"))) done += e.path().extension() == ".vdbvox-job";
    }
    kill(pid, SIGKILL);
    EXPECT_EQ(waitExit(pid), 128 + SIGKILL);
    ASSERT_GE(done, 3u) << "the batch did not get going: " << readFile(dir.file("log.txt"));
    std::set<std::string> recorded;
    for (const auto& e : fs::directory_iterator(dir.file("out")))
        if (e.path().extension() == ".vdbvox-job") recorded.insert(e.path().stem().string()); // "sN.mxo"
    ASSERT_LT(recorded.size(), 24u) << "the batch finished before it was killed";
    // No partial file: every output is complete or absent (temporaries aside, which a rerun ignores).
    const RunResult rerun = runTool("batch --glob '*.obj' --output 'out/{stem}.mxo' --res 160 --jobs 1 --solid", dir);
    ASSERT_EQ(rerun.exitCode, 0) << rerun.output;
    size_t skipped = 0;
    for (const auto& line : jsonLines(rerun.output)) {
        if (line.contains("summary")) continue;
        const std::string out = fs::path(line["output"].get<std::string>()).filename().string();
        EXPECT_EQ(line["status"], recorded.count(out) ? "skipped" : "ok") << out;
        skipped += line["status"] == "skipped";
    }
    EXPECT_EQ(skipped, recorded.size());
    for (int i = 0; i < 24; ++i) {
        const nlohmann::json v = infoJson("out/s" + std::to_string(i) + ".mxo", dir);
        EXPECT_GT(v["active_voxels"].get<int64_t>(), 0) << i;
    }
}
#endif

TEST(CliBatch, BadManifestsAndFlagsAreRefusedWithTheLine)
{
    TempDir dir;
    std::ofstream(dir.file("bad.jsonl")) << "{\"input\": \"a.obj\", \"output\": \"a.mxo\"}\n{\"input\": 3}\n";
    RunResult r = runTool("batch --manifest bad.jsonl", dir);
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("bad.jsonl:2: a value has the wrong type"), std::string::npos) << r.output;
    std::ofstream(dir.file("unknown.jsonl")) << "{\"input\": \"a.obj\", \"output\": \"a.mxo\", \"resolution\": 4}\n";
    r = runTool("batch --manifest unknown.jsonl", dir);
    EXPECT_NE(r.output.find("unknown.jsonl:1: unknown key \"resolution\""), std::string::npos) << r.output;
    r = runTool("batch --glob '*.obj' --output 'x/{stem}.mxo' --shard 3/3", dir);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--shard: expected i/N with 0 <= i < N"), std::string::npos) << r.output;
    r = runTool("batch --glob 'nothing/*.obj' --output 'x/{stem}.mxo'", dir);
    EXPECT_NE(r.output.find("matches no file"), std::string::npos) << r.output;
    writeSphereObj(dir.file("a.obj"));
    writeSphereObj(dir.file("b.obj"));
    r = runTool("batch --glob '*.obj' --output 'x/same.mxo'", dir);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("two jobs write"), std::string::npos) << r.output;
    r = runTool("batch --glob '*.obj' --output 'x/{stem}.{ext}'", dir);
    EXPECT_NE(r.output.find("unknown placeholder"), std::string::npos) << r.output;
}

TEST(CliBatch, TurntableRendersEveryFrameOnceAndAssemblesTheGif)
{
    TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    ASSERT_EQ(runTool("generate torus -o torus.mxo --res 48", dir).exitCode, 0);
    const std::string spin = "batch --turntable torus.mxo --frames 6 --size 64x36 -o frames --jobs 2";
    RunResult r = runTool(spin, dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    auto lines = jsonLines(r.output);
    ASSERT_EQ(lines.size(), 7u) << r.output;
    std::set<int> frames;
    for (size_t k = 0; k + 1 < lines.size(); ++k) {
        EXPECT_EQ(lines[k]["status"], "ok") << lines[k];
        frames.insert(lines[k]["frame"].get<int>());
    }
    EXPECT_EQ(frames, (std::set<int>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(lines.back()["gif"], "frames/frame.gif");
    // The camera turns: a torus seen from 0 and 60 degrees gives other pixels.
    EXPECT_NE(readFile(dir.file("frames/frame_0000.png")), readFile(dir.file("frames/frame_0001.png")));
    const std::string gif = readFile(dir.file("frames/frame.gif"));
    ASSERT_GE(gif.size(), 6u);
    EXPECT_EQ(gif.substr(0, 6), "GIF89a");
    size_t graphicControls = 0; // one Graphic Control Extension (0x21 0xF9 0x04) per frame
    for (size_t at = gif.find("\x21\xF9\x04"); at != std::string::npos; at = gif.find("\x21\xF9\x04", at + 3))
        ++graphicControls;
    EXPECT_EQ(graphicControls, 6u);

    // Rerun: nothing rendered again; a deleted frame is the only one redone.
    fs::remove(dir.file("frames/frame_0003.png"));
    r = runTool(spin, dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    lines = jsonLines(r.output);
    for (size_t k = 0; k + 1 < lines.size(); ++k)
        EXPECT_EQ(lines[k]["status"], lines[k]["frame"] == 3 ? "ok" : "skipped") << lines[k];
    // Another view is another job: nothing skipped.
    r = runTool(spin + " --shadows", dir);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(jsonLines(r.output).back()["ok"], 6) << r.output;

    // A shard renders its slice and leaves the GIF to the run that has every frame.
    size_t sharded = 0;
    for (int s = 0; s < 2; ++s) {
        r = runTool("batch --turntable ball.obj --res 24 --frames 5 --size 32x18 -o sharded --shard " +
                        std::to_string(s) + "/2",
                    dir);
        ASSERT_EQ(r.exitCode, 0) << r.output;
        lines = jsonLines(r.output);
        sharded += lines.size() - 1;
        EXPECT_FALSE(lines.back().contains("gif")) << r.output;
    }
    EXPECT_EQ(sharded, 5u);
    EXPECT_FALSE(fs::exists(dir.file("sharded/frame.gif")));
}

TEST(CliBatch, TurntableMistakesAreRefused)
{
    TempDir dir;
    writeSphereObj(dir.file("ball.obj"));
    // The default frame is a 640x360 preview (the PNG header's big-endian width and height).
    ASSERT_EQ(runTool("batch --turntable ball.obj --res 16 --frames 1 -o d --no-gif", dir).exitCode, 0);
    const std::string png = readFile(dir.file("d/frame_0000.png"));
    ASSERT_GE(png.size(), 24u);
    auto be32 = [&](size_t at) {
        return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
               (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
    };
    EXPECT_EQ(be32(16), 640u);
    EXPECT_EQ(be32(20), 360u);
    RunResult r = runTool("batch --glob '*.obj' --output 'x/{stem}.mxo' --frames 4", dir);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--frames applies to --turntable"), std::string::npos) << r.output;
    r = runTool("batch --turntable ball.obj -o f --frames 0", dir);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--frames must be 1.."), std::string::npos) << r.output;
    // A frame that shows nothing fails its job and writes no image.
    r = runTool("batch --turntable ball.obj --res 16 --frames 1 -o away --no-gif --camera 5,0,0 --look-at 10,0,0", dir);
    EXPECT_NE(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("every pixel of the 640x360 image is background"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.file("away/frame_0000.png")));
    r = runTool("batch --turntable missing.vdb -o f", dir);
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("missing.vdb"), std::string::npos) << r.output;
    r = runTool("batch --turntable ball.obj -o f --format txt", dir);
    EXPECT_NE(r.exitCode, 0);
    EXPECT_NE(r.output.find("txt"), std::string::npos) << r.output;
    r = runTool("batch --turntable ball.obj --glob '*.obj' -o f", dir);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("give one of"), std::string::npos) << r.output;
}
