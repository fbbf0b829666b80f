// viewer/view_server.h — `vdbvox view`: the sources on show, the HTTP
// requests the page makes and their answers, and the server around them.
//
// Runs on: host.  The handlers are plain functions of a request (path and
// query) to a response (status, type, body), so they are tested without a
// socket or a browser; ViewServer puts them behind cpp-httplib (loopback
// unless told otherwise).  Every request must carry the session token the
// command printed (else 403): other users of the machine and other pages in
// the browser cannot drive the renderer or read what it shows.  Frames are
// rendered one at a time; a request that a newer one from the same page has
// superseded before its turn came is answered 204 without rendering, so a
// dragging mouse never builds a queue.  Nothing on the file system is
// reachable from the page: the page is compiled into the binary and the
// only answers are rendered images and the sources' statistics.
#pragma once

#include "render_options.h"

#include "vdbvox/base/coord.h"
#include "vdbvox/base/math.h"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vdbvox {
class Volume;
struct Mesh;
class EmbreeRenderer;
} // namespace vdbvox

namespace vdbvox::cli {

/// One thing to look at: a voxel volume, or a mesh through the Embree
/// baseline (a mesh given to `view` becomes both: its voxels and itself).
struct ViewSource {
    std::string label;
    std::shared_ptr<const Volume> volume;         ///< null for a mesh source
    std::shared_ptr<const Mesh> mesh;             ///< null for a voxel source
    std::shared_ptr<const EmbreeRenderer> embree; ///< with `mesh`
    DVec3 lo{0.0}, hi{0.0};                       ///< world bounds
};

struct HttpRequest {
    std::string path;
    std::multimap<std::string, std::string> params;
};

struct HttpResponse {
    int status = 200;
    std::string contentType = "text/plain; charset=utf-8";
    std::string body;
    std::vector<std::pair<std::string, std::string>> headers;
};

/// Bounds on what a request may ask.
struct ViewLimits {
    int maxWidth = 3840;
    int maxHeight = 2160;
    size_t maxQueryParams = 40;
    size_t maxParamBytes = 256;
};

class ViewService {
public:
    /// `token`: the session secret every request must carry (`token=`).
    ViewService(std::vector<ViewSource> sources, std::string token, int threads, std::string device = "cpu");
    ~ViewService();

    /// Answers one request.  Thread-safe; renders are serialised.
    HttpResponse handle(const HttpRequest& request);

    const std::string& token() const { return mToken; }
    const std::vector<ViewSource>& sources() const { return mSources; }
    const ViewLimits& limits() const { return mLimits; }
    /// Frames rendered, and frames dropped as superseded (for tests).
    uint64_t framesRendered() const { return mRendered.load(); }
    uint64_t framesDropped() const { return mDropped.load(); }

private:
    HttpResponse page() const;
    HttpResponse info() const;
    HttpResponse frame(const HttpRequest& request, bool screenshot);

    std::vector<ViewSource> mSources;
    std::string mToken;
    int mThreads;
    std::string mDevice;
    ViewLimits mLimits;
    std::mutex mRenderMutex;
    std::mutex mSeqMutex;
    std::map<std::string, uint64_t> mLatestSeq; ///< per page (client id): the newest frame asked for
    std::atomic<uint64_t> mRendered{0};
    std::atomic<uint64_t> mDropped{0};
};

/// A random session token: 128 bits from the OS's entropy, as 32 hex digits.
std::string makeSessionToken();

/// The HTTP server around a ViewService (cpp-httplib, one worker per core).
class ViewServer {
public:
    explicit ViewServer(ViewService& service);
    ~ViewServer();
    /// Binds `host`:`port` (0: any free port); returns the port.  Throws
    /// vdbvox::Error naming the address when it cannot.
    int bind(const std::string& host, int port);
    /// Serves until stop(); returns when the server has stopped.
    void serve();
    /// Thread-safe: ends serve().
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace vdbvox::cli
