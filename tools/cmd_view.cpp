// cmd_view.cpp — `vdbvox view FILE...`: an interactive viewer in the
// browser, driven by our own renderer.  Loads voxel files and meshes (a mesh
// is voxelized with the convert options, and is also shown through its
// Embree render), serves the page and the frames on 127.0.0.1 (unless
// --listen says otherwise) with a session token in every URL, prints the
// URL, and runs until Ctrl-C.  Runs on: host.
#include "cli_util.h"
#include "commands.h"
#include "flag_rules.h"
#include "mesh_input.h"
#include "render_options.h"
#include "viewer/view_server.h"

#include "vdbvox/base/error.h"
#include "vdbvox/base/interrupt.h"
#include "vdbvox/base/system.h"
#include "vdbvox/mesh/mesh.h"
#include "vdbvox/mesh/mesh_io.h"
#include "vdbvox/render/embree/embree_renderer.h"
#include "vdbvox/volume/registry.h"
#include "vdbvox/volume/volume.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace vdbvox::cli {

namespace {

struct ViewCommandOptions {
    std::vector<std::string> inputs;
    int port = 8765;
    std::string listen = "127.0.0.1";
    bool open = false;
    std::string backend = "octree"; ///< what meshes are voxelized into
    std::string device = "cpu";
    OpenOptions openOptions;
    MeshVoxelizeOptions mesh;
};

void run(const CLI::App& cmd, const ViewCommandOptions& o)
{
    bool anyMesh = false;
    for (const std::string& in : o.inputs) anyMesh = anyMesh || isMeshFile(in);
    checkFlags(cmd, (anyMesh ? kMeshInput : 0u) | kVoxelInput, anyMesh ? "viewing a mesh" : "viewing voxel files");
    if (o.device != "cpu" && o.device != "cuda")
        throw UsageError("unknown --device '" + o.device + "' (known: cpu, cuda)");
    if (o.device == "cuda") requireCudaDevice();
    installInterruptHandler();

    std::vector<ViewSource> sources;
    for (const std::string& path : o.inputs) {
        if (isMeshFile(path)) {
            auto mesh = std::make_shared<Mesh>(loadMesh(path));
            Statistics stages;
            ViewSource voxels;
            voxels.label = path + " (voxels, " + o.backend + ")";
            voxels.volume = voxelizeMesh(*mesh, path, o.mesh, BackendRegistry::global().require(o.backend), stages);
            const WorldBox wb = voxels.volume->worldBounds();
            voxels.lo = wb.lo;
            voxels.hi = wb.hi;
            sources.push_back(std::move(voxels));
            if (!mesh->isPointCloud()) {
                ViewSource polygons;
                polygons.label = path + " (mesh, Embree)";
                polygons.mesh = mesh;
                polygons.embree = std::make_shared<EmbreeRenderer>(*mesh);
                mesh->bounds(polygons.lo, polygons.hi);
                sources.push_back(std::move(polygons));
            }
            continue;
        }
        ViewSource s;
        auto volume = BackendRegistry::global().open(path, o.openOptions);
        s.label = path + " (" + volume->backendName() + ")";
        if (volume->activeVoxelCount() == 0) throw Error(path + ": the volume is empty: nothing to view");
        const WorldBox wb = volume->worldBounds();
        s.lo = wb.lo;
        s.hi = wb.hi;
        s.volume = std::move(volume);
        sources.push_back(std::move(s));
    }

    ViewService service(std::move(sources), makeSessionToken(), o.mesh.threads, o.device);
    ViewServer server(service);
    const int port = server.bind(o.listen, o.port);
    const std::string host = o.listen == "0.0.0.0" ? "127.0.0.1" : o.listen;
    const std::string url = detail::concat("http://", host, ":", port, "/?token=", service.token());
    std::printf("vdbvox view: serving %zu source%s at\n  %s\n", service.sources().size(),
                service.sources().size() == 1 ? "" : "s", url.c_str());
    if (o.listen == "127.0.0.1")
        std::printf("(loopback only; from another machine: ssh -L %d:127.0.0.1:%d THIS_HOST, then open the URL "
                    "there)\n",
                    port, port);
    std::printf("Ctrl-C stops it.\n");
    std::fflush(stdout);
    if (o.open && !startDetached("xdg-open", url))
        std::fprintf(stderr, "vdbvox: warning: --open: xdg-open could not be started; open the URL yourself\n");
    std::thread watch([&] {
        while (!interruptRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        server.stop();
    });
    server.serve();
    setInterruptRequested(true); // ends the watcher if serve() returned by itself
    watch.join();
    std::printf("vdbvox view: stopped after %llu frames (%llu superseded and dropped)\n",
                static_cast<unsigned long long>(service.framesRendered()),
                static_cast<unsigned long long>(service.framesDropped()));
}

} // namespace

void addViewCommand(CLI::App& app)
{
    auto o = std::make_shared<ViewCommandOptions>();
    CLI::App* cmd = app.add_subcommand(
        "view", "an interactive viewer in the browser: serves voxel files (.vxd .mxo .svdag .vdb .nvdb .binvox .vox) "
                "and meshes (voxelized, and through Embree) rendered by our renderer, on 127.0.0.1 with a session "
                "token; prints the URL, Ctrl-C stops it");
    cmd->add_option("inputs", o->inputs, "voxel files or meshes to view")->required();
    cmd->add_option("--port", o->port, "TCP port (default 8765; 0: any free port)");
    cmd->add_option("--listen", o->listen,
                    "address to listen on (default 127.0.0.1, this machine only; 0.0.0.0 exposes the viewer, with "
                    "its token, to the network)");
    cmd->add_flag("--open", o->open, "open the URL in the default browser (xdg-open)");
    cmd->add_option("--backend", o->backend, "mesh inputs: the backend they are voxelized into (default octree)");
    cmd->add_option("--device", o->device, "render on cpu (default) or cuda");
    cmd->add_option("--res", o->mesh.res, "mesh inputs: voxels along the longest axis, padding included (default 256)");
    cmd->add_option("--voxel-size", o->mesh.voxelSize, "mesh inputs: voxel edge in mesh units (instead of --res)");
    cmd->add_option("--solid", o->mesh.solid, "mesh inputs: fill the inside (auto, exact, winding; as convert)")
        ->expected(0, 1)
        ->default_str("auto")
        ->check(CLI::IsMember({"auto", "exact", "winding"}));
    cmd->add_flag("--store-normals", o->mesh.storeNormals, "mesh inputs: keep each surface voxel's normal");
    cmd->add_option("--threads", o->mesh.threads, "render and voxelize threads (default: all)");
    cmd->add_option("--max-memory", o->mesh.maxMemory, "refuse work whose estimated memory exceeds this (e.g. 8G)");
    FlagRules& rules = flagRules(*cmd);
    for (const char* flag : {"inputs", "--listen", "--open", "--device", "--max-memory"}) rules.always(flag);
    rules.always("--port").range(0, 65535).meaning("0 = any free port");
    rules.always("--threads").atLeast(0).meaning("0 = all cores");
    const std::string meshInput = "mesh inputs (they are voxelized)";
    rules.when("--backend", kMeshInput, meshInput);
    rules.when("--res", kMeshInput, meshInput).range(1, 1 << 16);
    rules.when("--voxel-size", kMeshInput, meshInput).atLeast(0.0, true);
    rules.when("--solid", kMeshInput, meshInput);
    rules.when("--store-normals", kMeshInput, meshInput);
    cmd->callback([cmd, o] { run(*cmd, *o); });
}

} // namespace vdbvox::cli
