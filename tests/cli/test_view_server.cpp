// test_view_server.cpp — `vdbvox view`'s request handlers without a browser
// (ViewService::handle), and its HTTP server on a loopback port.
#include "test_util.h"

#include "viewer/jpeg_encoder.h"
#include "viewer/view_server.h"

#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/octree/octree_volume.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/procedural/generate.h"
#include "vdbvox/procedural/shapes.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <thread>

using namespace vdbvox;
using namespace vdbvox::cli;

namespace {

const std::string kToken = "0123456789abcdef0123456789abcdef";

ViewService makeService()
{
    auto tree = std::make_shared<OctreeVolume>(CoordBBox::fromDim(48, 48, 48), Transform(2.0 / 48, DVec3(-1.0)));
    generateInto(*tree, *makeShape("torus", {}), Rgba8(220, 120, 40, 255));
    ViewSource s;
    s.label = "torus";
    const WorldBox wb = tree->worldBounds();
    s.lo = wb.lo;
    s.hi = wb.hi;
    s.volume = tree;
    std::vector<ViewSource> sources;
    sources.push_back(s);
    return ViewService(std::move(sources), kToken, 2);
}

HttpRequest request(const std::string& path, std::multimap<std::string, std::string> params, bool withToken = true)
{
    if (withToken) params.emplace("token", kToken);
    return {path, std::move(params)};
}

std::multimap<std::string, std::string> frameParams(const std::string& extra_key = "", const std::string& value = "")
{
    std::multimap<std::string, std::string> p{{"eye", "2.2,1.4,2.6"}, {"target", "0,0,0"}, {"w", "160"}, {"h", "90"}};
    if (!extra_key.empty()) {
        p.erase(extra_key);
        p.emplace(extra_key, value);
    }
    return p;
}

/// Fraction of pixels that differ from the top-left one.
double coverage(const HttpResponse& r)
{
    std::vector<uint8_t> rgb;
    int w = 0, h = 0;
    if (!decodeJpeg(r.body, rgb, w, h)) return -1.0;
    size_t differ = 0;
    for (size_t i = 0; i < rgb.size(); i += 3)
        if (std::abs(int(rgb[i]) - rgb[0]) + std::abs(int(rgb[i + 1]) - rgb[1]) + std::abs(int(rgb[i + 2]) - rgb[2]) >
            24)
            ++differ;
    return double(differ) / double(size_t(w) * size_t(h));
}

} // namespace

TEST(ViewService, EveryRequestWithoutTheTokenIsForbidden)
{
    ViewService service = makeService();
    for (const char* path : {"/", "/api/info", "/api/frame", "/api/screenshot", "/nothing"}) {
        EXPECT_EQ(service.handle(request(path, frameParams(), false)).status, 403) << path;
        auto wrong = frameParams();
        wrong.emplace("token", "0123456789abcdef0123456789abcdee");
        EXPECT_EQ(service.handle({path, wrong}).status, 403) << path;
    }
    EXPECT_EQ(service.framesRendered(), 0u) << "nothing may render for a forbidden request";
    EXPECT_EQ(service.handle(request("/nothing", {})).status, 404);
}

TEST(ViewService, ThePageAndTheInfoDescribeTheSources)
{
    ViewService service = makeService();
    const HttpResponse page = service.handle(request("/", {}));
    EXPECT_EQ(page.status, 200);
    EXPECT_NE(page.contentType.find("text/html"), std::string::npos);
    EXPECT_NE(page.body.find("<canvas id=\"view\""), std::string::npos);
    EXPECT_EQ(page.body.find("http://"), std::string::npos) << "the page must fetch nothing from elsewhere";
    const HttpResponse info = service.handle(request("/api/info", {}));
    ASSERT_EQ(info.status, 200);
    const nlohmann::json j = nlohmann::json::parse(info.body);
    ASSERT_EQ(j["sources"].size(), 1u);
    EXPECT_EQ(j["sources"][0]["backend"], "octree");
    EXPECT_GT(j["sources"][0]["voxels"].get<uint64_t>(), 1000u);
    EXPECT_EQ(j["sources"][0]["lod_depth"], 6);
}

TEST(ViewService, FramesAreJpegsOfTheModelAndFollowTheirParameters)
{
    ViewService service = makeService();
    const HttpResponse first = service.handle(request("/api/frame", frameParams()));
    ASSERT_EQ(first.status, 200) << first.body;
    EXPECT_EQ(first.contentType, "image/jpeg");
    std::vector<uint8_t> rgb;
    int w = 0, h = 0;
    ASSERT_TRUE(decodeJpeg(first.body, rgb, w, h));
    EXPECT_EQ(w, 160);
    EXPECT_EQ(h, 90);
    EXPECT_GT(coverage(first), 0.05) << "the torus must show";
    const HttpResponse mip = service.handle(request("/api/frame", frameParams("mode", "mip")));
    ASSERT_EQ(mip.status, 200);
    EXPECT_NE(mip.body, first.body) << "another mode, another image";
    const HttpResponse moved = service.handle(request("/api/frame", frameParams("eye", "-2.6,0.5,1.0")));
    EXPECT_NE(moved.body, first.body) << "another camera, another image";
    const HttpResponse coarse = service.handle(request("/api/frame", frameParams("lod", "3")));
    ASSERT_EQ(coarse.status, 200) << coarse.body;
    EXPECT_NE(coarse.body, first.body) << "a coarser level of detail looks coarser";
    bool timed = false;
    for (const auto& [k, v] : first.headers) timed = timed || (k == "X-Vdbvox-Render-Ms" && std::stod(v) > 0.0);
    EXPECT_TRUE(timed) << "the render time travels with the frame";
    const HttpResponse shot = service.handle(request("/api/screenshot", frameParams()));
    ASSERT_EQ(shot.status, 200) << shot.body;
    EXPECT_EQ(shot.body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(ViewService, BadOrOversizedRequestsAreRefusedWithTheReason)
{
    ViewService service = makeService();
    struct Case {
        const char* key;
        const char* value;
        const char* expect;
    };
    for (const Case& c : {Case{"w", "100000", "16..3840"}, Case{"h", "nan", "h=nan"}, Case{"eye", "1,2", "x,y,z"},
                          Case{"eye", "1,2,inf", "finite"}, Case{"mode", "xray", "one of"}, Case{"src", "3", "src=3"},
                          Case{"lod", "99", "lod=99"}, Case{"client", "a/b", "letters"}}) {
        const HttpResponse r = service.handle(request("/api/frame", frameParams(c.key, c.value)));
        EXPECT_EQ(r.status, 400) << c.key << "=" << c.value;
        EXPECT_NE(r.body.find(c.expect), std::string::npos) << r.body;
    }
    auto many = frameParams();
    for (int i = 0; i < 50; ++i) many.emplace("k" + std::to_string(i), "v");
    EXPECT_EQ(service.handle(request("/api/frame", many)).status, 400);
    auto longValue = frameParams();
    longValue.emplace("x", std::string(1000, 'a'));
    EXPECT_EQ(service.handle(request("/api/frame", longValue)).status, 400);
    EXPECT_EQ(service.framesRendered(), 0u);
}

TEST(ViewService, ASupersededFrameIsDroppedNotRendered)
{
    ViewService service = makeService();
    auto newer = frameParams();
    newer.emplace("client", "page1");
    newer.emplace("seq", "7");
    ASSERT_EQ(service.handle(request("/api/frame", newer)).status, 200);
    auto older = frameParams("eye", "1,1,3");
    older.emplace("client", "page1");
    older.emplace("seq", "5");
    EXPECT_EQ(service.handle(request("/api/frame", older)).status, 204);
    EXPECT_EQ(service.framesRendered(), 1u);
    EXPECT_EQ(service.framesDropped(), 1u);
    // Another page's sequence is its own.
    auto other = frameParams();
    other.emplace("client", "page2");
    other.emplace("seq", "1");
    EXPECT_EQ(service.handle(request("/api/frame", other)).status, 200);
}

TEST(ViewServer, ServesOnLoopbackAndStopsCleanly)
{
    ViewService service = makeService();
    ViewServer server(service);
    const int port = server.bind("127.0.0.1", 0);
    ASSERT_GT(port, 0);
    std::thread serving([&] { server.serve(); });
    httplib::Client client("127.0.0.1", port);
    client.set_connection_timeout(5);
    client.set_read_timeout(30);
    // Wait for the listener (bound already: the first request may race the accept loop).
    httplib::Result r = client.Get("/api/info");
    for (int i = 0; i < 50 && !r; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        r = client.Get("/api/info");
    }
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 403);
    r = client.Get(("/api/info?token=" + kToken).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff");
    r = client.Post(("/api/info?token=" + kToken).c_str(), std::string(100000, 'x'), "text/plain");
    ASSERT_TRUE(r);
    EXPECT_NE(r->status, 200) << "no request with a body is answered";
    server.stop();
    serving.join();
}

TEST(ViewService, AMeshShowsThroughEmbreeBesideItsVoxels)
{
    const std::string path = test::sharedData("meshes/stanford/bunny/bun_zipper_res4.ply");
    if (path.empty()) GTEST_SKIP() << "../shared/data/meshes/stanford/bunny/bun_zipper_res4.ply is not present";
    auto mesh = std::make_shared<Mesh>(loadMesh(path));
    ViewSource polygons;
    polygons.label = "bunny (mesh)";
    polygons.mesh = mesh;
    polygons.embree = std::make_shared<EmbreeRenderer>(*mesh);
    mesh->bounds(polygons.lo, polygons.hi);
    std::vector<ViewSource> sources{polygons};
    ViewService service(std::move(sources), kToken, 2);
    const nlohmann::json info = nlohmann::json::parse(service.handle(request("/api/info", {})).body);
    EXPECT_EQ(info["sources"][0]["kind"], "mesh");
    EXPECT_EQ(info["sources"][0]["triangles"], mesh->triangles.size());
    const DVec3 c = (polygons.lo + polygons.hi) * 0.5;
    const std::string target = detail::concat(c.x, ",", c.y, ",", c.z);
    const std::string eye = detail::concat(c.x, ",", c.y, ",", c.z + 0.4);
    const HttpResponse r =
        service.handle(request("/api/frame", {{"eye", eye}, {"target", target}, {"w", "160"}, {"h", "120"}}));
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_GT(coverage(r), 0.05) << "the polygons must show";
}
