// render_options.h — the camera, light and mode flags shared by `render`,
// `demo` and the Python module's render(), their translation into
// RenderSettings, and the render itself on the device asked for.  Runs on: host.
#pragma once

#include "vdbvox/render/render_settings.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace vdbvox {
class Volume;
struct Mesh;
} // namespace vdbvox

namespace vdbvox::cli {

struct ViewOptions {
    std::string size = "1280x720";
    double fov = 45.0;
    std::string camera; ///< x,y,z world position; empty: auto-frame
    std::string lookAt; ///< x,y,z; default: centre of the volume's bounds
    std::string up = "0,1,0";
    std::string rotation; ///< yaw,pitch,roll degrees (instead of --look-at)
    std::vector<std::string> lights;
    bool shadows = false;
    std::string normals = "auto"; ///< auto: stored where the volume has them, else face
    double ortho = 0.0;           ///< orthographic view width (world units); 0 = perspective
    double orbit = 0.0;           ///< degrees to turn the camera about the vertical through the target
    std::string mode = "first";
    double ambient = 0.15;
    std::string background = "0,0,0,0";
    double opacityThreshold = 0.99;
    int spp = 1;         ///< samples per pixel: 1, 4, 9, ... (supersample.h)
    int shadowBlock = 1; ///< accumulate --shadows: voxels per light sample along each axis (1, 2, 4)
    int threads = 0;
    bool noAcceleration = false; ///< march the structure alone (no skip grid, no octree bricks)
    std::string simd = "auto";   ///< first-hit walks: auto, off (single rays), sse4, avx2
};

void addViewOptions(CLI::App& cmd, ViewOptions& o);
/// Settings for rendering `volume`; statistics notes (e.g. auto-framing) go to `notes`.
RenderSettings makeRenderSettings(const ViewOptions& o, const Volume& volume, Statistics& notes);
/// Points `settings` at the volume's stored normals where --normals asks
/// for them (stored, or auto when it has some); throws for --normals stored
/// on a volume without.  The volume must outlive the render.
void applyStoredNormals(RenderSettings& settings, const ViewOptions& o, const Volume& volume, Statistics& notes,
                        const std::string& noteKey = "normals");
/// Adds a note when the camera is inside the box [lo, hi] or faces away from it.
void noteCameraPlacement(const Camera& camera, const DVec3& lo, const DVec3& hi, Statistics& notes);
/// Throws, for the image about to be written to `output`, when every pixel
/// is the background of `o`: a render that shows nothing (a camera facing
/// away or beside the model, an empty volume) is a failed render, not an
/// image.  The warnings in `notes` say why where they know; `otherwise`
/// ends the message (another way out the command offers); `what` names the
/// images where there are several ("both": "every pixel of both WxH images").
void requireSomethingShown(const Image& image, const ViewOptions& o, const Statistics& notes, const std::string& output,
                           const std::string& otherwise = "", const std::string& what = "");
/// Whether every pixel of `image` is the background of `o`.
bool showsOnlyBackground(const Image& image, const ViewOptions& o);
/// The same for a scene occupying the world box [lo, hi] (e.g. a mesh).
RenderSettings makeRenderSettings(const ViewOptions& o, const DVec3& lo, const DVec3& hi, Statistics& notes);

/// Fails with one sentence when --device cuda cannot run here (never a silent CPU fallback).
void requireCudaDevice();

/// What to render besides the view: the device ("cpu" or "cuda"), the octree
/// level of detail (-1: the volume itself) and whether to keep the per-pixel
/// step counts (--heatmap).
struct RenderTarget {
    /// `lod` for --lod auto: the coarsest depth whose cells still project to
    /// at most one pixel where the volume is nearest the camera.
    static constexpr int kAutoLod = -2;
    std::string device = "cpu";
    int lod = -1;
    bool keepStepImage = false;
};

/// The tree depth of a volume with levels of detail (the octree and the
/// DAG: --lod applies), or -1.
int lodTreeDepth(const Volume& volume);
/// --lod's value: "auto" (RenderTarget::kAutoLod) or a tree depth >= 0.
int parseLodOption(const std::string& text);

/// The depth --lod auto picks for `volume` (an octree of `depth` levels) seen
/// by `camera`: cells of 2^(depth - result) voxels are the largest whose
/// footprint at the volume's nearest point is still at most a pixel.
int autoLodDepth(const Camera& camera, const Volume& volume, int depth);

/// Renders `volume` as `render` does: the settings from `view`, the notes
/// (mode, shadows, lights, camera placement, an empty volume) into `notes`.
RenderResult renderVolume(const Volume& volume, const ViewOptions& view, const RenderTarget& target, Statistics& notes);

/// The polygon baseline (Embree) of `mesh` under the same view; the BVH build
/// time goes to `buildMilliseconds`.  Point clouds are refused (`label` names it).
RenderResult renderMeshBaseline(const Mesh& mesh, const std::string& label, const ViewOptions& view, Statistics& notes,
                                double& buildMilliseconds);

} // namespace vdbvox::cli
