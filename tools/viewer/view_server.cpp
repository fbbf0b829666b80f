// viewer/view_server.cpp — the viewer's request handlers and its HTTP
// server (host).
#include "view_server.h"

#include "jpeg_encoder.h"
#include "viewer_page.h"

#include "vdbvox/base/binary_io.h"
#include "vdbvox/base/error.h"
#include "vdbvox/base/statistics.h"
#include "vdbvox/image/image.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/volume/volume.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace vdbvox::cli {

namespace {

HttpResponse text(int status, const std::string& message)
{
    HttpResponse r;
    r.status = status;
    r.body = message + "\n";
    return r;
}

/// A rejected parameter: answered 400 with the sentence.
struct BadRequest {
    std::string message;
};

const std::string* param(const HttpRequest& q, const std::string& key)
{
    const auto it = q.params.find(key);
    return it == q.params.end() ? nullptr : &it->second;
}

double number(const HttpRequest& q, const std::string& key, double fallback, double lo, double hi)
{
    const std::string* v = param(q, key);
    if (!v) return fallback;
    char* end = nullptr;
    const double d = std::strtod(v->c_str(), &end);
    if (v->empty() || *end != '\0' || !std::isfinite(d) || d < lo || d > hi)
        throw BadRequest{detail::concat(key, "=", *v, ": expected a number in ", lo, "..", hi)};
    return d;
}

/// "x,y,z" of finite numbers, returned as the same text for ViewOptions.
std::string vector3(const HttpRequest& q, const std::string& key, bool required)
{
    const std::string* v = param(q, key);
    if (!v) {
        if (required) throw BadRequest{key + ": missing (expected x,y,z)"};
        return "";
    }
    std::stringstream in(*v);
    std::string part;
    int n = 0;
    while (std::getline(in, part, ',')) {
        char* end = nullptr;
        const double d = std::strtod(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(d) || std::fabs(d) > 1e12)
            throw BadRequest{key + "=" + *v + ": expected three finite numbers x,y,z"};
        ++n;
    }
    if (n != 3) throw BadRequest{key + "=" + *v + ": expected three numbers x,y,z"};
    return *v;
}

std::string choice(const HttpRequest& q, const std::string& key, const std::string& fallback,
                   std::initializer_list<const char*> allowed)
{
    const std::string* v = param(q, key);
    if (!v) return fallback;
    std::string list;
    for (const char* a : allowed) {
        if (*v == a) return *v;
        list += (list.empty() ? "" : ", ") + std::string(a);
    }
    throw BadRequest{key + "=" + *v + ": expected one of " + list};
}

/// Compares without an early exit, so the time does not tell how much of a
/// guessed token was right.
bool sameSecret(const std::string& a, const std::string& b)
{
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

/// A pixel of the renderer (linear, premultiplied) over an opaque background.
Vec3 overBackground(const Vec4& p, const Vec3& background)
{
    const float a = std::clamp(p.w, 0.0f, 1.0f);
    return Vec3(p) + (1.0f - a) * background;
}

/// The frame as 8-bit sRGB over an opaque background (the renderer's
/// colours are linear and premultiplied).  The transfer function through a
/// table over 2^16 linear steps: a pow per channel cost ~50 ms a 1080p
/// frame, a quarter of the time from rest to the full frame.
std::vector<uint8_t> toRgb8(const Image& image, const Vec3& background)
{
    static const std::vector<uint8_t> encode = [] {
        std::vector<uint8_t> t(65536);
        for (size_t i = 0; i < t.size(); ++i) t[i] = uint8_t(std::lround(linearToSrgb(float(i) / 65535.0f) * 255.0f));
        return t;
    }();
    std::vector<uint8_t> rgb(size_t(image.width()) * size_t(image.height()) * 3);
    const auto& px = image.pixels();
    for (size_t i = 0; i < px.size(); ++i) {
        const Vec3 over = overBackground(px[i], background);
        for (int c = 0; c < 3; ++c)
            rgb[i * 3 + size_t(c)] = encode[size_t(std::clamp(over[c], 0.0f, 1.0f) * 65535.0f + 0.5f)];
    }
    return rgb;
}

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace

std::string makeSessionToken()
{
    std::random_device rd; // the OS's entropy source on Linux
    char hex[33];
    for (int i = 0; i < 4; ++i) std::snprintf(hex + 8 * i, 9, "%08x", unsigned(rd()));
    return std::string(hex, 32);
}

ViewService::ViewService(std::vector<ViewSource> sources, std::string token, int threads, std::string device)
    : mSources(std::move(sources)), mToken(std::move(token)), mThreads(threads), mDevice(std::move(device))
{
    VDBVOX_CHECK(!mSources.empty(), "the viewer needs a source");
    VDBVOX_CHECK(mToken.size() >= 16, "the session token is too short");
}

ViewService::~ViewService() = default;

HttpResponse ViewService::handle(const HttpRequest& request)
{
    if (request.params.size() > mLimits.maxQueryParams) return text(400, "too many query parameters");
    for (const auto& [k, v] : request.params)
        if (k.size() + v.size() > mLimits.maxParamBytes) return text(400, "query parameter '" + k + "' is too long");
    const std::string* token = param(request, "token");
    if (!token || !sameSecret(*token, mToken))
        return text(403, "forbidden: this viewer answers only requests that carry the token `vdbvox view` printed");
    try {
        if (request.path == "/") return page();
        if (request.path == "/api/info") return info();
        if (request.path == "/api/frame") return frame(request, false);
        if (request.path == "/api/screenshot") return frame(request, true);
    } catch (const BadRequest& e) {
        return text(400, e.message);
    } catch (const UsageError& e) {
        return text(400, e.what());
    } catch (const Error& e) {
        return text(500, e.what());
    }
    return text(404, "not found: " + request.path);
}

HttpResponse ViewService::page() const
{
    HttpResponse r;
    r.contentType = "text/html; charset=utf-8";
    r.body.assign(kViewerPage, kViewerPageSize);
    return r;
}

HttpResponse ViewService::info() const
{
    nlohmann::json sources = nlohmann::json::array();
    for (const ViewSource& s : mSources) {
        nlohmann::json j{{"label", s.label},
                         {"kind", s.volume ? "voxels" : "mesh"},
                         {"lo", {s.lo.x, s.lo.y, s.lo.z}},
                         {"hi", {s.hi.x, s.hi.y, s.hi.z}}};
        if (s.volume) {
            j["backend"] = s.volume->backendName();
            j["voxels"] = s.volume->activeVoxelCount();
            j["memory_bytes"] = uint64_t(s.volume->memoryBytes());
            j["lod_depth"] = lodTreeDepth(*s.volume);
            j["stored_normals"] = s.volume->normals() != nullptr;
        } else {
            j["triangles"] = uint64_t(s.mesh ? s.mesh->triangles.size() : 0);
        }
        sources.push_back(std::move(j));
    }
    HttpResponse r;
    r.contentType = "application/json";
    r.body = nlohmann::json{{"sources", sources},
                            {"device", mDevice},
                            {"max_width", mLimits.maxWidth},
                            {"max_height", mLimits.maxHeight}}
                 .dump();
    return r;
}

HttpResponse ViewService::frame(const HttpRequest& q, bool screenshot)
{
    const int src = int(number(q, "src", 0, 0, double(mSources.size() - 1)));
    const ViewSource& source = mSources[size_t(src)];
    ViewOptions view;
    const int w = int(number(q, "w", 960, 16, mLimits.maxWidth));
    const int h = int(number(q, "h", 540, 16, mLimits.maxHeight));
    view.size = detail::concat(w, "x", h);
    view.camera = vector3(q, "eye", true);
    view.lookAt = vector3(q, "target", true);
    if (param(q, "up")) view.up = vector3(q, "up", true);
    view.fov = number(q, "fov", 45.0, 1.0, 170.0);
    view.mode = choice(q, "mode", "first", {"first", "average", "mip", "accumulate"});
    view.shadows = choice(q, "shadows", "0", {"0", "1"}) == "1";
    view.normals = choice(q, "normals", "auto", {"auto", "face", "stored"});
    const std::string light = vector3(q, "light", false);
    if (!light.empty()) view.lights = {light};
    const Vec3 bg(float(number(q, "bgr", 0.08, 0, 1)), float(number(q, "bgg", 0.09, 0, 1)),
                  float(number(q, "bgb", 0.11, 0, 1)));
    // The renderer's background is linear; the page's colour picker is sRGB.
    const Vec3 bgLinear(srgbToLinear(bg.x), srgbToLinear(bg.y), srgbToLinear(bg.z));
    view.background = detail::concat(bgLinear.x, ",", bgLinear.y, ",", bgLinear.z, ",1");
    view.threads = mThreads;
    const int quality = int(number(q, "q", 85, 10, 95));
    const uint64_t seq = uint64_t(number(q, "seq", 0, 0, 9e15));
    std::string client;
    if (const std::string* c = param(q, "client")) {
        if (c->size() > 64 ||
            !std::all_of(c->begin(), c->end(), [](char ch) { return std::isalnum((unsigned char)ch); }))
            throw BadRequest{"client: expected up to 64 letters and digits"};
        client = *c;
    }
    RenderTarget target;
    target.device = mDevice;
    const int lodDepth = source.volume ? lodTreeDepth(*source.volume) : -1;
    const int lod = int(number(q, "lod", -1, -2, lodDepth < 0 ? -1 : lodDepth));
    target.lod = lod == -2 ? RenderTarget::kAutoLod : lod;

    if (!screenshot && !client.empty()) {
        std::lock_guard<std::mutex> lock(mSeqMutex);
        uint64_t& latest = mLatestSeq[client];
        latest = std::max(latest, seq);
        if (mLatestSeq.size() > 256) mLatestSeq.erase(mLatestSeq.begin()); // bounded: old pages forgotten
    }
    std::lock_guard<std::mutex> renderLock(mRenderMutex);
    if (!screenshot && !client.empty()) {
        std::lock_guard<std::mutex> lock(mSeqMutex);
        if (seq < mLatestSeq[client]) {
            ++mDropped;
            HttpResponse r;
            r.status = 204;
            r.headers.push_back({"X-Vdbvox-Dropped", "superseded by a newer frame"});
            return r;
        }
    }
    Statistics notes;
    RenderResult result;
    if (source.volume) {
        result = renderVolume(*source.volume, view, target, notes);
    } else {
        RenderSettings settings = makeRenderSettings(view, source.lo, source.hi, notes);
        result = source.embree->render(settings);
    }
    ++mRendered;
    HttpResponse r;
    if (screenshot) {
        // PNG through the image writer (OpenImageIO), via a private file.
        const std::string path =
            (std::filesystem::temp_directory_path() / ("vdbvox-view-" + makeSessionToken() + ".png")).string();
        Image opaque(result.image.width(), result.image.height());
        for (size_t i = 0; i < opaque.pixels().size(); ++i)
            opaque.pixels()[i] = Vec4(overBackground(result.image.pixels()[i], bgLinear), 1.0f);
        opaque.write(path);
        r.body = readBytes(path);
        std::error_code ec;
        std::filesystem::remove(path, ec);
        r.contentType = "image/png";
        r.headers.push_back({"Content-Disposition", "attachment; filename=\"vdbvox-view.png\""});
    } else {
        r.body = encodeJpeg(toRgb8(result.image, bgLinear), w, h, quality);
        r.contentType = "image/jpeg";
    }
    const double mrays =
        result.renderMilliseconds > 0.0 ? double(result.rays) / (result.renderMilliseconds * 1e3) : 0.0;
    r.headers.push_back({"X-Vdbvox-Render-Ms", detail::concat(result.renderMilliseconds)});
    r.headers.push_back({"X-Vdbvox-Mrays", detail::concat(mrays)});
    r.headers.push_back({"X-Vdbvox-Seq", detail::concat(seq)});
    if (const auto* d = notes.find("lod_depth"))
        if (const auto* depth = std::get_if<int64_t>(d)) r.headers.push_back({"X-Vdbvox-Lod", detail::concat(*depth)});
    return r;
}

// --- the server ---------------------------------------------------------

struct ViewServer::Impl {
    ViewService& service;
    httplib::Server server;
    explicit Impl(ViewService& s) : service(s) {}
};

ViewServer::ViewServer(ViewService& service) : mImpl(std::make_unique<Impl>(service))
{
    httplib::Server& s = mImpl->server;
    s.set_payload_max_length(4096); // the page sends no bodies
    s.new_task_queue = [] { return new httplib::ThreadPool(4); };
    auto route = [this](const httplib::Request& req, httplib::Response& res) {
        HttpRequest q;
        q.path = req.path;
        q.params.insert(req.params.begin(), req.params.end());
        const HttpResponse a = mImpl->service.handle(q);
        res.status = a.status;
        for (const auto& [k, v] : a.headers) res.set_header(k.c_str(), v);
        res.set_header("Cache-Control", "no-store");
        res.set_header("X-Content-Type-Options", "nosniff");
        res.set_header("Referrer-Policy", "no-referrer");
        res.set_header("Content-Security-Policy",
                       "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                       "img-src 'self' blob:; connect-src 'self'");
        if (a.status != 204) res.set_content(a.body, a.contentType.c_str());
    };
    s.Get(R"(/.*)", route);
}

ViewServer::~ViewServer() = default;

int ViewServer::bind(const std::string& host, int port)
{
    httplib::Server& s = mImpl->server;
    const int bound = port == 0 ? s.bind_to_any_port(host.c_str()) : (s.bind_to_port(host.c_str(), port) ? port : -1);
    if (bound <= 0)
        throw Error(detail::concat("cannot listen on ", host, ":", port,
                                   port == 0 ? "" : " (in use? try --port 0 for any free port)"));
    return bound;
}

void ViewServer::serve()
{
    mImpl->server.listen_after_bind();
}

void ViewServer::stop()
{
    mImpl->server.stop();
}

} // namespace vdbvox::cli
