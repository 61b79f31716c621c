// The studio's shell, private to app/studio: the window, ImGui and the
// frame loop (studio_app.cpp), and the panels, timeline, prompts, viewport
// and scene (studio_panels.cpp, studio_view.cpp) as thin views over the
// UI-free StudioDocument (document.h) and PredictionJobs
// (prediction_jobs.h); scripts run through ScriptRunner (script_runner.h).
// The public entry point is studio_app.h.
#pragma once

#include "app/studio/studio_app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "renderer/gl.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "app/studio/document.h"
#include "app/studio/playback.h"
#include "app/studio/prediction_jobs.h"
#include "app/studio/script.h"
#include "app/studio/script_runner.h"
#include "app/studio/session.h"
#include "app/studio/worker.h"
#include "ml/predictor.h"
#include "ml/runtime.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "renderer/clip_view.h"
#include "renderer/gl_renderer.h"
#include "renderer/render_job.h"
#include "renderer/surface.h"

namespace ainb::studio::detail {

using Clock = std::chrono::steady_clock;
constexpr float kRadToDeg = 57.29578f;

inline std::string g_dropped_path;  // set by the GLFW drop callback, read by the UI loop
inline void OnDrop(GLFWwindow*, int count, const char** paths) {
  if (count > 0) g_dropped_path = paths[0];
}

inline ImU32 ToImColor(const glm::vec4& linear, float alpha = 1.0f) {
  auto srgb = [](float c) { return std::pow(std::clamp(c, 0.0f, 1.0f), 1.0f / 2.2f); };
  return ImGui::ColorConvertFloat4ToU32(ImVec4(srgb(linear.r), srgb(linear.g), srgb(linear.b), alpha));
}

// Text prompt for paths (ImGui has no file dialog; paths are typed).
struct PathPrompt {
  enum class Purpose { kNone, kOpenClip, kOpenSession, kSaveSession, kExportGlb, kExportBvh, kScreenshot, kFilmstrip };
  Purpose purpose = Purpose::kNone;
  char path[1024] = {};
  bool per_segment = false;
  bool open_requested = false;
};

class Studio : public ScriptHost {
 public:
  explicit Studio(const StudioOptions& o) : opt_(o) {}
  int Run();

  // ScriptHost
  void Screenshot(const std::string& path) override { pending_screenshot_ = path; }
  void Filmstrip(const std::string& path) override { WriteFilmstrip(path); }
  renderer::BodyLibrary& Bodies() override { return bodies_; }

 private:
  // ---- shell ----
  void Init();
  // One UI frame; false once the studio should close.
  bool Frame(int tick, int frames_to_run);
  void Shutdown();
  void WriteFilmstrip(const std::string& path);
  void Autosave();
  // Runs `action`, showing a failure in the error window (the state stays).
  template <typename F>
  void Try(F&& action) {
    try {
      action();
    } catch (const std::exception& e) {
      ShowError(e.what());
    }
  }
  // A live edit of the last stage's placement (CanPlaceTarget): only
  // its transitions are regenerated (superseding a running job).
  void PlacementChanged();

  // ---- UI (studio_panels.cpp, studio_view.cpp) ----
  void DrawMenu();
  // Records the current ImGui window's rectangle (inside its rounding) as
  // covering the viewport this frame, so the 3D pass skips it.
  void MarkWindowOpaque();
  void DrawPredictPanel();
  void DrawJobControls();
  void DrawInspectPanel();
  void DrawTimeline();
  void DrawPrompts();
  void DrawMessages();
  void HandleShortcuts();
  void HandleViewport();
  void BuildScene(renderer::Scene& scene);
  void AddPlacementArrow(renderer::Scene& scene) const;
  void ShowError(const std::string& message) { errors_.push_back(message); }
  void Ask(PathPrompt::Purpose purpose, const char* default_path);

  StudioOptions opt_;
  StudioDocument doc_;
  std::unique_ptr<PredictionJobs> jobs_;
  std::unique_ptr<ScriptRunner> script_;

  renderer::OverlayOptions overlays_;
  renderer::Camera camera_;
  bool follow_ = true;
  bool show_help_ = false;
  bool show_placement_ = true;
  bool quit_prompt_ = false;
  bool quit_ = false;
  bool restore_prompt_ = false;
  std::vector<std::string> errors_;
  std::vector<std::string> recent_;
  PathPrompt prompt_;
  char chain_action_[64] = {};
  int chain_gait_ = 0;
  int retransition_gait_ = -1;  // -1 = the prediction's own

  std::unique_ptr<renderer::Surface> surface_;
  std::unique_ptr<renderer::GlRenderer> gl_;
  renderer::BodyLibrary bodies_;
  bool offscreen_ = false;
  std::string pending_screenshot_;
  std::string pending_filmstrip_;
  bool script_done_ = true;
  double last_time_ = 0.0;
  int exit_code_ = 0;

  std::vector<double> frame_ms_, frame_ms_busy_;
  double first_frame_ms_ = 0.0;        // start-up (body mesh, shader compilation): reported apart
  std::vector<glm::vec4> ui_opaque_px_;  // this frame's opaque panels (MarkWindowOpaque)
  Clock::time_point last_autosave_ = Clock::now();
};

}  // namespace ainb::studio::detail
