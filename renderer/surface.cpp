#include "renderer/surface.h"

#include <cstdlib>
#include <stdexcept>

#include <stb/stb_image_write.h>

#include "motion/file_util.h"
#include "renderer/gl.h"

namespace ainb::renderer {

std::vector<uint8_t> Surface::ReadPixelsRgba() const {
  const int w = Width(), h = Height();
  std::vector<uint8_t> px(static_cast<size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  // GL's origin is bottom-left: flip to top row first.
  std::vector<uint8_t> row(static_cast<size_t>(w) * 4);
  for (int y = 0; y < h / 2; ++y) {
    uint8_t* a = &px[static_cast<size_t>(y) * w * 4];
    uint8_t* b = &px[static_cast<size_t>(h - 1 - y) * w * 4];
    std::copy(a, a + row.size(), row.begin());
    std::copy(b, b + row.size(), a);
    std::copy(row.begin(), row.end(), b);
  }
  return px;
}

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
