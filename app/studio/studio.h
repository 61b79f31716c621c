// The studio's application class, private to app/studio: its state and
// methods, defined by responsibility in studio_document.cpp (sources,
// sessions, predictions, jobs, exports), studio_panels.cpp (ImGui panels,
// timeline, shortcuts, viewport, scene) and studio_app.cpp (the script
// interpreter and the frame loop). The public entry point is studio_app.h.
#pragma once

#include "app/studio/studio_app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "renderer/gl.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "app/studio/playback.h"
#include "app/studio/script.h"
#include "app/studio/session.h"
#include "app/studio/worker.h"
#include "ml/predictor.h"
#include "ml/runtime.h"
#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/contact_heights.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/foot_lock.h"
#include "motion/gltf_export.h"
#include "motion/import.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/transitions.h"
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

inline motion::Gait GaitOrThrow(const std::string& name) {
  const auto g = motion::ParseGait(name);
  if (!g) throw motion::Error("unknown gait '" + name + "' (valid: Walk, Jog, Run, Step)");
  return *g;
}

// What the worker hands back: the prediction and what was asked for.
struct JobOutput {
  enum class Kind { kPredict, kRetransition, kChain } kind = Kind::kPredict;
  ml::Prediction prediction;
  StudioSession request;
  int prefix_frames = 0;  // kPredict: source frames before the history window
};

// A sample as the UI shows it: the source before the history window, then
// the prediction (history window + transition + target [+ more stages]).
struct DisplaySample {
  std::unique_ptr<motion::Clip> clip;
  std::vector<renderer::ClipSegment> segments;
  std::unique_ptr<renderer::PreparedClip> prepared;  // opaque (chosen)
  std::unique_ptr<renderer::PreparedClip> ghost;     // translucent (show all)
};

struct CompareView {
  std::string method;  // "" = off
  std::unique_ptr<motion::Clip> clip;
  std::unique_ptr<renderer::PreparedClip> prepared;
  motion::SlidingStats sliding;
};

// Text prompt for paths (ImGui has no file dialog; paths are typed).
struct PathPrompt {
  enum class Purpose { kNone, kOpenClip, kOpenSession, kSaveSession, kExportGlb, kExportBvh, kScreenshot, kFilmstrip };
  Purpose purpose = Purpose::kNone;
  char path[1024] = {};
  bool per_segment = false;
  bool open_requested = false;
};

class Studio {
 public:
  explicit Studio(const StudioOptions& o) : opt_(o) {}
  int Run();

 private:
  // ---- documents ----
  void LoadSource(const std::string& path);
  void OpenSession(const std::string& path);
  void SaveSessionTo(const std::string& path);
  std::pair<int, int> HistoryRange() const;  // first frame, count
  motion::Clip HistoryClip() const;
  void ClearPrediction();
  void RebuildDisplay();
  void RebuildCompare();
  // prediction_ from raw_prediction_ (locked or not), then the display.
  void ApplyFootLock();
  void MarkDirty() { dirty_ = true; }

  // ---- prediction ----
  void LoadModels();
  ml::PredictOptions MakePredictOptions(const StudioSession& s) const;
  void StartPredict();
  void StartRetransition(const std::string& gait);
  void StartChain(const std::string& action, const std::string& gait);
  void PollWorker();
  void ApplyResult(JobOutput out);

  // ---- exports ----
  void ExportGlb(const std::string& path, bool per_segment);
  void ExportBvh(const std::string& path);
  void WriteFilmstrip(const std::string& path);

  // ---- UI ----
  void DrawMenu();
  // Records the current ImGui window's rectangle (inside its rounding) as
  // covering the viewport this frame, so the 3D pass skips it.
  void MarkWindowOpaque();
  void DrawPredictPanel();
  void DrawInspectPanel();
  void DrawTimeline();
  void DrawPrompts();
  void DrawMessages();
  void HandleShortcuts();
  void HandleViewport();
  void BuildScene(renderer::Scene& scene);
  void AddPlacementArrow(renderer::Scene& scene) const;
  void ShowError(const std::string& message) { errors_.push_back(message); }

  // ---- scripted mode ----
  // Runs script commands until one needs frames to pass; false when the
  // script is finished.
  bool StepScript();
  void RunCommand(const ScriptCommand& c);

  const motion::Clip& Displayed() const;
  const renderer::PreparedClip& DisplayedPrepared() const;

  StudioOptions opt_;
  // Source clip (the loaded history file) and its prepared view.
  std::unique_ptr<motion::Clip> source_;
  std::unique_ptr<renderer::PreparedClip> source_prepared_;
  std::string source_name_ = "built-in walk";
  StudioSession session_;
  bool dirty_ = false;
  std::string session_path_;

  std::unique_ptr<ml::Predictor> predictor_;  // before worker_: outlives the worker thread
  std::string model_status_;
  std::vector<std::string> actions_;
  std::unique_ptr<JobWorker<JobOutput>> worker_;

  // The models' own output, and what is shown and exported: the same through
  // the foot lock (motion/foot_lock.h) when session_.foot_lock is on.
  std::optional<ml::Prediction> raw_prediction_;
  std::optional<ml::Prediction> prediction_;
  int prefix_frames_ = 0;  // source frames before the prediction's history window
  std::vector<DisplaySample> display_;
  CompareView compare_;

  Playback playback_{1, 30.0f};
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

  std::vector<ScriptCommand> script_;
  size_t script_pos_ = 0;
  int script_wait_frames_ = 0;
  bool script_waiting_ = false;
  // The last job's failure (its message) until a script has seen it: a
  // script fails on it unless its next command is `expect_state failed`.
  std::optional<std::string> job_failure_;
  int exit_code_ = 0;

  std::vector<double> frame_ms_, frame_ms_busy_;
  double first_frame_ms_ = 0.0;        // start-up (body mesh, shader compilation): reported apart
  std::vector<glm::vec4> ui_opaque_px_;  // this frame's opaque panels (MarkWindowOpaque)
  Clock::time_point last_autosave_ = Clock::now();
};

}  // namespace ainb::studio::detail
