// glad first: it stands in for <GL/gl.h>, which osmesa.h would include.
#include "renderer/gl.h"

#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "renderer/surface.h"

namespace ainb::renderer {
namespace {

GLADapiproc LoadOsmesa(const char* name) { return reinterpret_cast<GLADapiproc>(OSMesaGetProcAddress(name)); }

class OffscreenSurface final : public Surface {
 public:
  OffscreenSurface(int width, int height) : width_(width), height_(height) {
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
      throw std::runtime_error("offscreen surface: size must be 1..8192 pixels");
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 8,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("offscreen surface: OSMesa could not create a GL 3.3 core context");
    buffer_.resize(static_cast<size_t>(width) * height * 4);
    MakeCurrent();
    if (!gladLoadGL(LoadOsmesa)) throw std::runtime_error("offscreen surface: could not load OpenGL functions");
  }
  ~OffscreenSurface() override {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  SurfaceKind Kind() const override { return SurfaceKind::kOffscreen; }
  int Width() const override { return width_; }
  int Height() const override { return height_; }
  void MakeCurrent() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
      throw std::runtime_error("offscreen surface: OSMesaMakeCurrent failed");
  }
  bool PollShouldClose() override { return false; }
  void Present() override { glFinish(); }

 private:
  int width_, height_;
  OSMesaContext ctx_ = nullptr;
  std::vector<uint8_t> buffer_;
};

}  // namespace

std::unique_ptr<Surface> CreateOffscreenSurface(int width, int height) {
  return std::make_unique<OffscreenSurface>(width, height);
}

}  // namespace ainb::renderer
