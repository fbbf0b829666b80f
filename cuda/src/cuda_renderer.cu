// cuda_renderer.cu — CUDA instantiation of the shared kernel body (render_kernel.h)
// for every view of VolumeView, the upload of a view's buffer, and event timing.
// Runs on: host (launch, uploads) and device (renderKernel).
#include "vdbvox/cuda/cuda_renderer.h"

#include "cuda_check.h"

#include "vdbvox/base/error.h"
#include "vdbvox/render/render_kernel.h"
#include "vdbvox/render/frame_params.h"
#include "vdbvox/render/supersample.h"

#include <cuda_runtime.h>

#include <algorithm>
#include <vector>

namespace vdbvox {

namespace {

/// One thread per pixel; the very shadePixel<View> the CPU renderer runs.
template <class View>
__global__ void renderKernel(View view, FrameParams fp, float4* pixels, uint32_t* steps)
{
    const int x = int(blockIdx.x * blockDim.x + threadIdx.x);
    const int y = int(blockIdx.y * blockDim.y + threadIdx.y);
    if (x >= fp.width || y >= fp.height) return;
    const PixelResult p = shadePixel(view, fp, x, y);
    const size_t i = size_t(y) * size_t(fp.width) + size_t(x);
    pixels[i] = make_float4(p.colour.x, p.colour.y, p.colour.z, p.colour.w);
    steps[i] = p.steps;
}

/// A device allocation freed on scope exit (also when an exception unwinds).
class DeviceBuffer {
public:
    explicit DeviceBuffer(size_t bytes) : mBytes(bytes)
    {
        if (bytes) VDBVOX_CUDA_CHECK(cudaMalloc(&mPtr, bytes));
    }
    ~DeviceBuffer()
    {
        if (mPtr) cudaFree(mPtr);
    }
    DeviceBuffer(const DeviceBuffer&) = delete;
    DeviceBuffer& operator=(const DeviceBuffer&) = delete;
    void* get() const { return mPtr; }
    size_t bytes() const { return mBytes; }

private:
    void* mPtr = nullptr;
    size_t mBytes = 0;
};

class CudaEvent {
public:
    CudaEvent() { VDBVOX_CUDA_CHECK(cudaEventCreate(&mEvent)); }
    ~CudaEvent() { cudaEventDestroy(mEvent); }
    CudaEvent(const CudaEvent&) = delete;
    CudaEvent& operator=(const CudaEvent&) = delete;
    cudaEvent_t get() const { return mEvent; }

private:
    cudaEvent_t mEvent = nullptr;
};

/// Device copy of a view's one buffer, and the view rebound to it.  Every
/// view is pointer-free apart from that buffer (views/volume_view.h), so one
/// body serves them all: a new view needs no upload code of its own.  A
/// NanoVDB grid is copied the same way, not through nanovdb::CudaDeviceBuffer,
/// whose error path calls exit() and would end the program without our
/// file-and-line error (see docs/ARCHITECTURE.md).
template <class View>
struct DeviceView {
    DeviceBuffer buffer;
    View view;
    explicit DeviceView(const View& host) : buffer(size_t(host.bufferBytes()))
    {
        if (buffer.bytes())
            VDBVOX_CUDA_CHECK(cudaMemcpy(buffer.get(), host.buffer(), buffer.bytes(), cudaMemcpyHostToDevice));
        view = host.withBuffer(buffer.get());
    }
    size_t bytes() const { return buffer.bytes(); }
};

template <class View>
void renderOnDevice(const View& hostView, const FrameParams& hostFp, const RenderSettings& settings, RenderResult& out)
{
    CudaEvent uploadStart, uploadEnd, renderStart, renderEnd;
    VDBVOX_CUDA_CHECK(cudaEventRecord(uploadStart.get()));
    DeviceView<View> device(hostView);
    DeviceView<NormalView> normals(hostFp.normals); // stored normals, if any: their own buffer
    FrameParams fp = hostFp;
    fp.normals = normals.view;
    VDBVOX_CUDA_CHECK(cudaEventRecord(uploadEnd.get()));

    const size_t pixelCount = size_t(fp.width) * size_t(fp.height);
    DeviceBuffer pixels(pixelCount * sizeof(float4));
    DeviceBuffer steps(pixelCount * sizeof(uint32_t));
    const dim3 block(unsigned(std::max(1, settings.blockWidth)), unsigned(std::max(1, settings.blockHeight)));
    VDBVOX_CHECK(block.x * block.y <= 1024, "CUDA block ", block.x, "x", block.y, " exceeds 1024 threads");
    const dim3 grid((unsigned(fp.width) + block.x - 1) / block.x, (unsigned(fp.height) + block.y - 1) / block.y);
    auto* px = static_cast<float4*>(pixels.get());
    auto* st = static_cast<uint32_t*>(steps.get());

    // Warm-up frame: first-launch costs (module load, caches) stay out of the timing.
    renderKernel<<<grid, block>>>(device.view, fp, px, st);
    VDBVOX_CUDA_CHECK(cudaGetLastError());
    VDBVOX_CUDA_CHECK(cudaDeviceSynchronize());
    VDBVOX_CUDA_CHECK(cudaEventRecord(renderStart.get()));
    renderKernel<<<grid, block>>>(device.view, fp, px, st);
    VDBVOX_CUDA_CHECK(cudaGetLastError());
    VDBVOX_CUDA_CHECK(cudaEventRecord(renderEnd.get()));
    VDBVOX_CUDA_CHECK(cudaEventSynchronize(renderEnd.get()));

    float uploadMs = 0.0f, renderMs = 0.0f;
    VDBVOX_CUDA_CHECK(cudaEventElapsedTime(&uploadMs, uploadStart.get(), uploadEnd.get()));
    VDBVOX_CUDA_CHECK(cudaEventElapsedTime(&renderMs, renderStart.get(), renderEnd.get()));
    out.uploadMilliseconds = uploadMs;
    out.renderMilliseconds = renderMs;
    out.deviceBytes = device.bytes() + normals.bytes() + pixels.bytes() + steps.bytes();

    std::vector<float4> hostPixels(pixelCount);
    std::vector<uint32_t> hostSteps(pixelCount);
    VDBVOX_CUDA_CHECK(cudaMemcpy(hostPixels.data(), px, pixels.bytes(), cudaMemcpyDeviceToHost));
    VDBVOX_CUDA_CHECK(cudaMemcpy(hostSteps.data(), st, steps.bytes(), cudaMemcpyDeviceToHost));
    for (size_t i = 0; i < pixelCount; ++i) {
        const float4 p = hostPixels[i];
        out.image.pixels()[i] = Vec4(p.x, p.y, p.z, p.w);
        out.totalSteps += hostSteps[i];
        out.maxSteps = std::max(out.maxSteps, hostSteps[i]);
    }
    if (settings.keepStepImage) out.steps = std::move(hostSteps);
}

} // namespace

bool CudaRenderer::deviceAvailable(std::string* reason)
{
    int count = 0;
    const cudaError_t status = cudaGetDeviceCount(&count);
    if (status != cudaSuccess || count == 0) {
        if (reason)
            *reason = std::string("no CUDA device is available on this machine (") +
                      (status != cudaSuccess ? cudaGetErrorString(status) : "the driver reports 0 devices") + ")";
        cudaGetLastError(); // clear the sticky error so later calls start clean
        return false;
    }
    return true;
}

std::string CudaRenderer::deviceName()
{
    if (!deviceAvailable()) return {};
    cudaDeviceProp prop{};
    if (cudaGetDeviceProperties(&prop, 0) != cudaSuccess) return {};
    return prop.name;
}

RenderResult CudaRenderer::render(const VolumeView& view, const Transform& xform, const RenderSettings& settings) const
{
    // Anti-aliasing takes the CPU's samples (supersample.h): the frame k times larger, filtered on the host.
    if (settings.samplesPerPixel != 1)
        return renderWithSamples(settings, [&](const RenderSettings& s) { return render(view, xform, s); });
    std::string reason;
    if (!deviceAvailable(&reason)) throw Error("--device cuda: " + reason);
    const FrameParams fp = makeFrameParams(settings, xform);
    RenderResult out;
    out.device = "cuda:" + deviceName();
    out.threads = 0;
    out.image = Image(fp.width, fp.height, settings.background);
    out.rays = uint64_t(fp.width) * uint64_t(fp.height);
    std::visit([&](const auto& v) { renderOnDevice(v, fp, settings, out); }, view);
    return out;
}

} // namespace vdbvox
