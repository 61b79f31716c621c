// One rendering surface interface, two backends chosen at start-up: a GLFW
// window (the studio) and an OSMesa offscreen context (CLI, tests, no
// display). Both give an OpenGL 3.3+ core context loaded through glad.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct GLFWwindow;

namespace ainb::renderer {

enum class SurfaceKind { kWindow, kOffscreen };

class Surface {
 public:
  virtual ~Surface() = default;
  virtual SurfaceKind Kind() const = 0;
  // Framebuffer size in pixels.
  virtual int Width() const = 0;
  virtual int Height() const = 0;
  // Makes the context current on the calling thread.
  virtual void MakeCurrent() = 0;
  // Window: polls events and returns true once the user asked to close.
  // Offscreen: always false.
  virtual bool PollShouldClose() = 0;
  // Window: presents the back buffer. Offscreen: finishes rendering.
  virtual void Present() = 0;
  // The GLFW window, or nullptr offscreen.
  virtual GLFWwindow* Window() { return nullptr; }
  // Reads the current framebuffer as tightly packed RGBA8, top row first.
  std::vector<uint8_t> ReadPixelsRgba() const;
  // "OpenGL <version> (<renderer>)".
  std::string GlDescription() const;
};

// Reads the current context's framebuffer (width x height) as tightly
// packed RGBA8, top row first.
std::vector<uint8_t> ReadFramebufferRgba(int width, int height);

// An offscreen OSMesa context of width x height pixels. Throws
// std::runtime_error with a readable reason when unavailable.
std::unique_ptr<Surface> CreateOffscreenSurface(int width, int height);
// A GLFW window. Throws std::runtime_error when no display is available.
std::unique_ptr<Surface> CreateWindowSurface(int width, int height, const std::string& title);
// True when a window can probably be opened ($DISPLAY or $WAYLAND_DISPLAY set).
bool DisplayAvailable();

// Writes RGBA8 pixels (top row first) as PNG, atomically. Throws
// std::runtime_error naming the path on failure.
void WritePng(const std::string& path, int width, int height, const std::vector<uint8_t>& rgba);

}  // namespace ainb::renderer
