#include "renderer/surface.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <stb/stb_image_write.h>

#include "motion/file_util.h"
#include "renderer/gl.h"

namespace ainb::renderer {

std::vector<uint8_t> ReadFramebufferRgba(int w, int h) {
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  // GL's origin is bottom-left: flip to top row first.
  const size_t row = static_cast<size_t>(w) * 4;
  for (int y = 0; y < h / 2; ++y) std::swap_ranges(&px[y * row], &px[y * row] + row, &px[(h - 1 - y) * row]);
  return px;
}

std::vector<uint8_t> Surface::ReadPixelsRgba() const { return ReadFramebufferRgba(Width(), Height()); }

std::string Surface::GlDescription() const {
  const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string("OpenGL ") + (v ? v : "?") + " (" + (r ? r : "?") + ")";
}

bool DisplayAvailable() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

void WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba) {
  if (rgba.size() != static_cast<size_t>(width) * height * 4) throw std::runtime_error(path + ": pixel buffer size mismatch");
  std::string bytes;
  auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, width, height, 4, rgba.data(), width * 4))
    throw std::runtime_error(path + ": PNG encoding failed");
  motion::WriteFileAtomic(path, bytes);
}

}  // namespace ainb::renderer
