#include <stdexcept>

#include "renderer/gl.h"
#include "renderer/surface.h"

#include <GLFW/glfw3.h>

namespace ainb::renderer {
namespace {

class WindowSurface final : public Surface {
 public:
  WindowSurface(int width, int height, const std::string& title) {
    if (!glfwInit()) throw std::runtime_error("window: GLFW could not initialise (no display?)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw std::runtime_error("window: could not open a GL 3.3 core window");
    }
    MakeCurrent();
    glfwSwapInterval(1);
    if (!gladLoadGL(glfwGetProcAddress)) throw std::runtime_error("window: could not load OpenGL functions");
  }
  ~WindowSurface() override {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
  }
  SurfaceKind Kind() const override { return SurfaceKind::kWindow; }
  int Width() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  int Height() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }
  void MakeCurrent() override { glfwMakeContextCurrent(window_); }
  bool PollShouldClose() override {
    glfwPollEvents();
    return glfwWindowShouldClose(window_);
  }
  void Present() override { glfwSwapBuffers(window_); }
  GLFWwindow* Window() override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<Surface> CreateWindowSurface(int width, int height, const std::string& title) {
  return std::make_unique<WindowSurface>(width, height, title);
}

}  // namespace ainb::renderer
