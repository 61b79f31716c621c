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

namespace ainb::studio {
namespace {

using Clock = std::chrono::steady_clock;
constexpr float kRadToDeg = 57.29578f;

std::string g_dropped_path;  // set by the GLFW drop callback, read by the UI loop
void OnDrop(GLFWwindow*, int count, const char** paths) {
  if (count > 0) g_dropped_path = paths[0];
}

ImU32 ToImColor(const glm::vec4& linear, float alpha = 1.0f) {
  auto srgb = [](float c) { return std::pow(std::clamp(c, 0.0f, 1.0f), 1.0f / 2.2f); };
  return ImGui::ColorConvertFloat4ToU32(ImVec4(srgb(linear.r), srgb(linear.g), srgb(linear.b), alpha));
}

renderer::SegmentKind KindOf(const std::string& name) {
  return name == "history" ? renderer::SegmentKind::kHistory
         : name == "transition" ? renderer::SegmentKind::kTransition
                                : renderer::SegmentKind::kTarget;
}

motion::Gait GaitOrThrow(const std::string& name) {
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
  int exit_code_ = 0;

  std::vector<double> frame_ms_, frame_ms_busy_;
  double first_frame_ms_ = 0.0;        // start-up (body mesh, shader compilation): reported apart
  std::vector<glm::vec4> ui_opaque_px_;  // this frame's opaque panels (MarkWindowOpaque)
  Clock::time_point last_autosave_ = Clock::now();
};

// ---------------------------------------------------------------- documents

void Studio::LoadSource(const std::string& path) {
  std::unique_ptr<motion::Clip> clip;
  std::string name;
  if (path.empty() || path == "builtin") {
    clip = std::make_unique<motion::Clip>(motion::MakeBuiltinWalk());
    name = "built-in walk";
  } else {
    motion::ImportOptions o;
    o.target_fps = 30.0f;
    clip = std::make_unique<motion::Clip>(motion::ImportClip(path, o).clip);
    name = path;
  }
  if (clip->FrameCount() < 5) throw motion::Error(path + ": only " + std::to_string(clip->FrameCount()) + " frames; a history needs at least 5");
  auto prepared = std::make_unique<renderer::PreparedClip>(renderer::PreparedClip::Make(*clip));
  // Replace only once everything succeeded: a bad file keeps the previous state.
  worker_->Cancel();
  source_ = std::move(clip);
  source_prepared_ = std::move(prepared);
  source_name_ = name;
  session_.history_path = path.empty() ? "builtin" : path;
  session_.history_end_frame = -1;
  ClearPrediction();
  AddRecentFile(path);
  recent_ = LoadRecentFiles();
  playback_.Reset(source_->FrameCount(), source_->Fps());
  playback_.Play();
  MarkDirty();
}

void Studio::OpenSession(const std::string& path) {
  const StudioSession s = LoadSession(path);
  LoadSource(s.history_path);  // throws (keeping the old state) when the history is gone
  session_ = s;
  session_path_ = path;
  if (session_.has_prediction) {
    session_.has_prediction = false;
    StartPredict();  // re-run: deterministic for the stored seeds; chain + retransition follow in ApplyResult
  }
  dirty_ = false;
}

void Studio::SaveSessionTo(const std::string& path) {
  StudioSession s = session_;
  s.has_prediction = prediction_.has_value();
  SaveSession(path, s);
  session_path_ = path;
  dirty_ = false;
}

std::pair<int, int> Studio::HistoryRange() const {
  const int n = source_->FrameCount();
  const int end = session_.history_end_frame < 0 ? n - 1 : std::min(session_.history_end_frame, n - 1);
  const int count = std::clamp(session_.history_frames, 5, end + 1);
  return {end - count + 1, count};
}

motion::Clip Studio::HistoryClip() const {
  const auto [first, count] = HistoryRange();
  if (count < 5) throw motion::Error("the history needs at least 5 frames before \"now\" (move the playhead later)");
  return source_->Slice(first, count);
}

void Studio::ClearPrediction() {
  raw_prediction_.reset();
  prediction_.reset();
  display_.clear();
  compare_ = CompareView{};
  session_.chain.clear();
  session_.transition_seed = 0;
  session_.transition_gait.clear();
  session_.chosen_sample = 0;
}

const motion::Clip& Studio::Displayed() const {
  return display_.empty() ? *source_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].clip;
}
const renderer::PreparedClip& Studio::DisplayedPrepared() const {
  return display_.empty() ? *source_prepared_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].prepared;
}

void Studio::ApplyFootLock() {
  prediction_ = raw_prediction_;
  if (prediction_ && session_.foot_lock)
    for (ml::PredictedSample& s : prediction_->samples) {
      s.clip = motion::LockFeet(s.clip, s.history_frames).clip;
      s.transition_sliding = motion::AnalyzeContacts(s.clip.Slice(s.history_frames, s.transition_frames)).stats;
    }
  RebuildDisplay();
}

void Studio::RebuildDisplay() {
  display_.clear();
  if (!prediction_) {
    playback_.Reset(source_->FrameCount(), source_->Fps());
    return;
  }
  const motion::Clip prefix = source_->Slice(0, std::max(prefix_frames_, 1));
  for (const ml::PredictedSample& s : prediction_->samples) {
    DisplaySample d;
    d.clip = std::make_unique<motion::Clip>(prefix_frames_ > 0 ? motion::ConcatClips({&prefix, &s.clip}, "prediction") : s.clip);
    for (const ml::PredictedSegment& seg : s.segments) {
      const bool first_history = seg.name == "history" && seg.first == 0;
      // The source before the history window counts as history too.
      d.segments.push_back({KindOf(seg.name), first_history ? 0 : seg.first + prefix_frames_,
                            first_history ? seg.count + prefix_frames_ : seg.count});
    }
    d.prepared = std::make_unique<renderer::PreparedClip>(renderer::PreparedClip::Make(*d.clip, d.segments));
    d.ghost = std::make_unique<renderer::PreparedClip>(*d.prepared);  // same FK and contacts, translucent
    d.ghost->opacity = 0.3f;
    display_.push_back(std::move(d));
  }
  session_.chosen_sample = std::clamp(session_.chosen_sample, 0, static_cast<int>(display_.size()) - 1);
  playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
  RebuildCompare();
}

void Studio::RebuildCompare() {
  compare_ = CompareView{};
  if (session_.compare == "none" || display_.empty() || !prediction_) return;
  const ml::PredictedSample& s = prediction_->samples[session_.chosen_sample];
  int tr = -1;
  for (int i = 0; i < static_cast<int>(s.segments.size()); ++i)
    if (s.segments[i].name == "transition") tr = i;
  if (tr < 1 || tr + 1 >= static_cast<int>(s.segments.size())) return;
  const motion::Clip& full = *display_[session_.chosen_sample].clip;
  const int t_first = s.segments[tr].first + prefix_frames_, t_count = s.segments[tr].count;
  const motion::Clip before = full.Slice(0, t_first);
  const motion::Clip after = full.Slice(t_first + t_count, full.FrameCount() - t_first - t_count);
  const motion::Clip tr_clip = motion::MakeTransition(motion::ParseTransitionMethod(session_.compare), before, after, t_count);
  compare_.method = session_.compare;
  compare_.clip = std::make_unique<motion::Clip>(motion::ConcatClips({&before, &tr_clip, &after}, "compare"));
  compare_.sliding = motion::AnalyzeContacts(tr_clip).stats;
  // Beside the AinB body, 1 m to the right of the history's last heading.
  const float yaw = motion::RootHeadingRad(full, std::max(t_first - 1, 0));
  const glm::vec3 right(-std::cos(yaw), 0.0f, std::sin(yaw));
  compare_.prepared = std::make_unique<renderer::PreparedClip>(
      renderer::PreparedClip::Make(*compare_.clip, display_[session_.chosen_sample].segments, right * 1.0f, 0.45f));
}

// --------------------------------------------------------------- prediction

void Studio::LoadModels() {
  const std::string dir = opt_.model_dir.empty() ? ml::DefaultModelDir() : opt_.model_dir;
  const std::string mdm = opt_.mdm.empty() ? dir + "/mdm.safetensors" : opt_.mdm;
  const std::string vae = opt_.vae.empty() ? dir + "/ainb_vae_t40.safetensors" : opt_.vae;
  std::string sampler = opt_.sampler;
  std::error_code ec;
  if (sampler.empty() && std::filesystem::exists(dir + "/ainb_sampler.safetensors", ec)) sampler = dir + "/ainb_sampler.safetensors";
  try {
    predictor_ = ml::Predictor::Load(mdm, vae, sampler);
    actions_ = predictor_->Actions();
    model_status_ = std::filesystem::path(mdm).filename().string() + " + " + std::filesystem::path(vae).filename().string() +
                    (predictor_->HasSampler() ? " + sampler" : "");
  } catch (const std::exception& e) {
    predictor_.reset();
    model_status_ = std::string("models not loaded: ") + e.what();
    ShowError(model_status_);
  }
}

ml::PredictOptions Studio::MakePredictOptions(const StudioSession& s) const {
  ml::PredictOptions o;
  o.samples = s.samples;
  o.diffusion_steps = s.diffusion_steps;
  // A fixed scale only applies to a model trained for guidance.
  o.guidance = s.auto_guidance || !(predictor_ && predictor_->SupportsGuidance()) ? NAN : s.guidance;
  o.seed = s.seed;
  o.turn_deg = s.random_turn ? NAN : s.turn_deg;
  o.distance_m = s.auto_distance ? NAN : s.distance_m;
  o.use_sampler = s.use_sampler;
  return o;
}

void Studio::StartPredict() {
  if (!predictor_) return ShowError("cannot predict: " + model_status_);
  if (session_.action.empty() && !actions_.empty()) session_.action = actions_[0];
  motion::Clip history = HistoryClip();
  const StudioSession request = session_;
  const int prefix = HistoryRange().first;
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, history, request, prefix, this_opts = MakePredictOptions(request)](const JobContext& ctx) {
    ml::PredictOptions o = this_opts;
    o.progress = [&ctx](const std::string& stage, int k, int n) { return ctx.Report(stage, k, n); };
    JobOutput out;
    out.request = request;
    out.prefix_frames = prefix;
    out.prediction = p->Predict(history, request.action, GaitOrThrow(request.gait), o);
    // A session re-run: the regenerated transitions and chained stages too.
    if (!request.transition_gait.empty() || request.transition_seed > 0) {
      const motion::Gait g = GaitOrThrow(request.transition_gait.empty() ? request.gait : request.transition_gait);
      for (size_t i = 0; i < out.prediction.samples.size(); ++i)
        out.prediction.samples[i] = p->Retransition(out.prediction.samples[i], g, request.transition_seed + i, o);
    }
    for (const ChainedStage& st : request.chain) {
      ml::PredictOptions co = o;
      co.seed = st.seed;
      const int from = std::min<int>(st.from_sample, static_cast<int>(out.prediction.samples.size()) - 1);
      ml::Prediction next = p->Continue(out.prediction.samples[from], st.action, GaitOrThrow(st.gait), co);
      next.mdm_ms += out.prediction.mdm_ms;
      next.vae_ms += out.prediction.vae_ms;
      out.prediction = std::move(next);
    }
    return out;
  });
}

void Studio::StartRetransition(const std::string& gait) {
  if (!predictor_ || !prediction_) return;
  StudioSession request = session_;
  request.transition_seed = session_.transition_seed + 1000 + session_.seed;  // a new z
  request.transition_gait = gait;
  const ml::Prediction current = *raw_prediction_;  // the models' own targets, re-locked after
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, current, request, o = MakePredictOptions(request)](const JobContext& ctx) {
    JobOutput out;
    out.kind = JobOutput::Kind::kRetransition;
    out.request = request;
    out.prediction = current;
    const motion::Gait g = GaitOrThrow(request.transition_gait.empty() ? request.gait : request.transition_gait);
    const int n = static_cast<int>(current.samples.size());
    for (int i = 0; i < n; ++i) {
      if (!ctx.Report("transition", i, n)) throw ml::PredictionCancelled();
      out.prediction.samples[i] = p->Retransition(current.samples[i], g, request.transition_seed + i, o);
    }
    return out;
  });
}

void Studio::StartChain(const std::string& action, const std::string& gait) {
  if (!predictor_ || !prediction_) return;
  StudioSession request = session_;
  ChainedStage st{action, gait, session_.seed + 7919ull * (session_.chain.size() + 1), session_.chosen_sample};
  request.chain.push_back(st);
  const ml::PredictedSample from = prediction_->samples[session_.chosen_sample];
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, from, st, request, base = MakePredictOptions(request)](const JobContext& ctx) {
    ml::PredictOptions o = base;
    o.seed = st.seed;
    o.progress = [&ctx](const std::string& stage, int k, int n) { return ctx.Report(stage, k, n); };
    JobOutput out;
    out.kind = JobOutput::Kind::kChain;
    out.request = request;
    out.prediction = p->Continue(from, st.action, GaitOrThrow(st.gait), o);
    return out;
  });
}

void Studio::PollWorker() {
  if (worker_->State() == JobState::kFailed) {
    const std::string e = worker_->Error();
    worker_->DismissError();
    if (e != "prediction cancelled") ShowError("prediction failed: " + e);
  }
  if (auto r = worker_->TakeResult()) ApplyResult(std::move(*r));
}

void Studio::ApplyResult(JobOutput out) {
  if (out.kind == JobOutput::Kind::kPredict) {
    prefix_frames_ = out.prefix_frames;
    const int chosen = session_.chosen_sample;
    session_.action = out.request.action;
    session_.chain = out.request.chain;
    session_.transition_seed = out.request.transition_seed;
    session_.transition_gait = out.request.transition_gait;
    session_.chosen_sample = std::min(chosen, static_cast<int>(out.prediction.samples.size()) - 1);
  } else {
    session_.chain = out.request.chain;
    session_.transition_seed = out.request.transition_seed;
    session_.transition_gait = out.request.transition_gait;
    if (out.kind == JobOutput::Kind::kChain) session_.chosen_sample = 0;
  }
  raw_prediction_ = std::move(out.prediction);
  session_.has_prediction = true;
  ApplyFootLock();
  playback_.Stop();
  playback_.Play();
  MarkDirty();
}

// ------------------------------------------------------------------ exports

void Studio::ExportGlb(const std::string& path, bool per_segment) {
  std::vector<motion::Clip> keep;  // clips the animations point at
  std::vector<std::pair<std::string, std::vector<motion::GltfAnimation::Segment>>> meta;
  std::vector<int> which;
  if (display_.empty()) {
    which.push_back(-1);
  } else if (session_.show_all_samples) {
    for (int i = 0; i < static_cast<int>(display_.size()); ++i) which.push_back(i);
  } else {
    which.push_back(session_.chosen_sample);
  }
  for (int i : which) {
    const motion::Clip& c = i < 0 ? *source_ : *display_[i].clip;
    std::vector<renderer::ClipSegment> segs =
        i < 0 ? std::vector<renderer::ClipSegment>{{renderer::SegmentKind::kHistory, 0, c.FrameCount()}} : display_[i].segments;
    const std::string base = i < 0 ? std::string("history") : "sample_" + std::to_string(i);
    if (per_segment) {
      for (size_t k = 0; k < segs.size(); ++k) {
        keep.push_back(c.Slice(segs[k].first, segs[k].count));
        meta.push_back({base + "_" + std::to_string(k) + "_" + renderer::SegmentName(segs[k].kind),
                        {{renderer::SegmentName(segs[k].kind), 0, segs[k].count}}});
      }
    } else {
      keep.push_back(c);
      std::vector<motion::GltfAnimation::Segment> s;
      for (const auto& seg : segs) s.push_back({renderer::SegmentName(seg.kind), seg.first, seg.count});
      meta.push_back({base, s});
    }
  }
  std::vector<motion::GltfAnimation> anims;
  for (size_t k = 0; k < keep.size(); ++k) anims.push_back({meta[k].first, &keep[k], meta[k].second});
  const motion::GltfSkinnedMesh body = renderer::ToGltfMesh(bodies_.For(keep[0].GetSkeleton()));
  motion::WriteGlbFile(path, anims, {&body});
  std::printf("wrote %s (%zu animation(s))\n", path.c_str(), anims.size());
}

void Studio::ExportBvh(const std::string& path) {
  motion::WriteBvhFile(Displayed(), path);
  std::printf("wrote %s\n", path.c_str());
}

void Studio::WriteFilmstrip(const std::string& path) {
  renderer::Scene scene;
  const renderer::PreparedClip& pc = DisplayedPrepared();
  renderer::OverlayOptions ov = overlays_;
  ov.ghost_count = 0;
  const float spread = renderer::AddFilmstrip(scene, pc, 10, ov, bodies_);
  renderer::FinishScene(scene, {&pc}, ov);
  const int w = surface_->Width(), h = surface_->Height();
  const renderer::Camera cam = renderer::FilmstripCamera(scene, pc, static_cast<float>(w) / h, spread);
  ImGuiContext* studio_ui = ImGui::GetCurrentContext();
  renderer::OffscreenUi ui;
  const std::vector<uint8_t> px = renderer::RenderSceneToPixels(*gl_, ui, scene, cam, w, h);
  ImGui::SetCurrentContext(studio_ui);
  renderer::WritePng(path, w, h, px);
  std::printf("wrote %s\n", path.c_str());
}

// ----------------------------------------------------------------------- UI

void Studio::DrawMenu() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    auto ask = [&](PathPrompt::Purpose p, const char* def) {
      prompt_.purpose = p;
      std::snprintf(prompt_.path, sizeof prompt_.path, "%s", def);
      prompt_.open_requested = true;
    };
    if (ImGui::MenuItem("Open clip...", "Ctrl+O")) ask(PathPrompt::Purpose::kOpenClip, "");
    if (ImGui::BeginMenu("Open recent", !recent_.empty())) {
      for (const std::string& r : recent_)
        if (ImGui::MenuItem(r.c_str())) {
          try {
            LoadSource(r);
          } catch (const std::exception& e) {
            ShowError(e.what());
          }
        }
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Built-in walk")) LoadSource("builtin");
    ImGui::Separator();
    if (ImGui::MenuItem("Open session...")) ask(PathPrompt::Purpose::kOpenSession, "session.json");
    if (ImGui::MenuItem("Save session", "Ctrl+S")) {
      if (session_path_.empty()) ask(PathPrompt::Purpose::kSaveSession, "session.json");
      else SaveSessionTo(session_path_);
    }
    if (ImGui::MenuItem("Save session as...")) ask(PathPrompt::Purpose::kSaveSession, "session.json");
    ImGui::Separator();
    if (ImGui::MenuItem("Export glTF (.glb)...", "Ctrl+E")) ask(PathPrompt::Purpose::kExportGlb, "prediction.glb");
    if (ImGui::MenuItem("Export BVH...")) ask(PathPrompt::Purpose::kExportBvh, "prediction.bvh");
    if (ImGui::MenuItem("Screenshot...")) ask(PathPrompt::Purpose::kScreenshot, "screenshot.png");
    if (ImGui::MenuItem("Filmstrip PNG...")) ask(PathPrompt::Purpose::kFilmstrip, "filmstrip.png");
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) quit_prompt_ = dirty_ && !offscreen_, quit_ = !quit_prompt_;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Contacts", nullptr, &overlays_.contacts);
    ImGui::MenuItem("Sliding footprints", nullptr, &overlays_.slide);
    ImGui::MenuItem("Root path", nullptr, &overlays_.trajectory);
    ImGui::MenuItem("Skeleton", nullptr, &overlays_.skeleton);
    ImGui::MenuItem("Placement arrow", nullptr, &show_placement_);
    ImGui::MenuItem("Follow camera", nullptr, &follow_);
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::MenuItem("Shortcuts", "F1", &show_help_);
    ImGui::EndMenu();
  }
  ImGui::TextDisabled("   %s", model_status_.c_str());
  MarkWindowOpaque();
  ImGui::EndMainMenuBar();
}

void Studio::MarkWindowOpaque() {
  const ImGuiStyle& style = ImGui::GetStyle();
  if (style.Colors[ImGuiCol_WindowBg].w < 1.0f) return;  // see-through: the scene shows
  const ImVec2 p = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  const float inset = style.WindowRounding + style.WindowBorderSize;
  ui_opaque_px_.push_back({p.x + inset, p.y, size.x - 2 * inset, size.y - inset});
}

void Studio::DrawPredictPanel() {
  ImGui::SetNextWindowPos(ImVec2(8, 28), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(330, 0), ImVec2(330, 10000));
  ImGui::Begin("Predict", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::TextWrapped("History: %s", source_name_.c_str());
  const auto [h_first, h_count] = HistoryRange();
  ImGui::Text("%d frames; now = frame %d, history %d..%d", source_->FrameCount(), h_first + h_count - 1, h_first, h_first + h_count - 1);
  if (ImGui::Button("Now = playhead") && display_.empty()) {
    session_.history_end_frame = std::max(playback_.Frame(), 4);
    MarkDirty();
  }
  ImGui::SameLine();
  if (ImGui::Button("Now = end")) {
    session_.history_end_frame = -1;
    MarkDirty();
  }
  if (ImGui::SliderInt("History", &session_.history_frames, 5, 120, "%d frames")) MarkDirty();
  ImGui::Separator();
  // Future action.
  const char* current = session_.action.empty() ? (actions_.empty() ? "(no model)" : actions_[0].c_str()) : session_.action.c_str();
  if (ImGui::BeginCombo("Action", current)) {
    for (const std::string& a : actions_)
      if (ImGui::Selectable(a.c_str(), a == session_.action)) {
        session_.action = a;
        MarkDirty();
      }
    ImGui::EndCombo();
  }
  ImGui::TextUnformatted("Transition");
  for (const std::string& g : motion::GaitNames()) {
    ImGui::SameLine();
    if (ImGui::RadioButton(g.c_str(), session_.gait == g)) {
      session_.gait = g;
      MarkDirty();
    }
  }
  if (ImGui::SliderInt("Samples", &session_.samples, 1, 16)) MarkDirty();
  int seed = static_cast<int>(session_.seed);
  if (ImGui::InputInt("Seed", &seed)) {
    session_.seed = static_cast<uint64_t>(std::max(seed, 0));
    MarkDirty();
  }
  if (ImGui::SliderInt("Steps", &session_.diffusion_steps, 5, 1000, "%d DDIM", ImGuiSliderFlags_Logarithmic)) MarkDirty();
  if (predictor_ && predictor_->SupportsGuidance()) {
    if (ImGui::Checkbox("Default guidance", &session_.auto_guidance)) MarkDirty();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Classifier-free guidance: higher follows the action more closely, lower varies more (1 = none).");
    if (!session_.auto_guidance && ImGui::SliderFloat("Guidance", &session_.guidance, 0.0f, 6.0f, "%.1f")) MarkDirty();
  }
  if (ImGui::Checkbox("Random heading change", &session_.random_turn)) MarkDirty();
  if (!session_.random_turn && ImGui::SliderFloat("Turn", &session_.turn_deg, -180.0f, 180.0f, "%.0f deg")) MarkDirty();
  if (ImGui::Checkbox("Auto distance", &session_.auto_distance)) MarkDirty();
  if (!session_.auto_distance && ImGui::SliderFloat("Distance", &session_.distance_m, 0.0f, 8.0f, "%.2f m")) MarkDirty();
  ImGui::TextDisabled("Ctrl+drag on the ground places the target.");
  if (predictor_ && predictor_->HasSampler() && ImGui::Checkbox("Diversity sampler", &session_.use_sampler)) MarkDirty();
  ImGui::Separator();
  const JobState st = worker_->State();
  ImGui::BeginDisabled(!predictor_);
  if (ImGui::Button(worker_->Busy() ? "Restart (P)" : "Predict (P)", ImVec2(140, 0))) {
    try {
      StartPredict();
    } catch (const std::exception& e) {
      ShowError(e.what());
    }
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!worker_->Busy());
  if (ImGui::Button("Cancel (Esc)", ImVec2(140, 0))) worker_->Cancel();
  ImGui::EndDisabled();
  if (worker_->Busy()) {
    const JobProgress p = worker_->Progress();
    const float frac = p.steps > 0 ? static_cast<float>(p.step) / p.steps : 0.0f;
    const float overall = p.stage == "target" ? 0.9f * frac : p.stage == "transition" ? 0.9f + 0.1f * frac : 0.0f;
    char label[96];
    std::snprintf(label, sizeof label, "%s %s %d/%d", JobStateName(st), p.stage.c_str(), p.step, p.steps);
    ImGui::ProgressBar(overall, ImVec2(-1, 0), label);
  } else {
    ImGui::TextDisabled("last job %.0f ms", worker_->LastJobMs());
  }
  if (prediction_) {
    ImGui::Separator();
    ImGui::TextUnformatted("Keep the targets:");
    const char* gnames[] = {"same gait", "Walk", "Jog", "Run", "Step"};
    ImGui::SetNextItemWidth(110);
    int gi = retransition_gait_ + 1;
    if (ImGui::Combo("##regait", &gi, gnames, 5)) retransition_gait_ = gi - 1;
    ImGui::SameLine();
    if (ImGui::Button("New transition (T)"))
      StartRetransition(retransition_gait_ < 0 ? "" : motion::GaitNames()[retransition_gait_]);
    ImGui::TextUnformatted("Then:");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    if (ImGui::BeginCombo("##chainact", chain_action_[0] ? chain_action_ : "action")) {
      for (const std::string& a : actions_)
        if (ImGui::Selectable(a.c_str())) std::snprintf(chain_action_, sizeof chain_action_, "%s", a.c_str());
      ImGui::EndCombo();
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    const char* gn[] = {"Walk", "Jog", "Run", "Step"};
    ImGui::Combo("##chaingait", &chain_gait_, gn, 4);
    ImGui::SameLine();
    ImGui::BeginDisabled(chain_action_[0] == 0);
    if (ImGui::Button("Chain")) StartChain(chain_action_, gn[chain_gait_]);
    ImGui::EndDisabled();
  }
  MarkWindowOpaque();
  ImGui::End();
}

void Studio::DrawInspectPanel() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 318, 28), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(310, 0), ImVec2(310, 10000));
  ImGui::Begin("Inspect", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  const motion::Clip& c = Displayed();
  const auto& stats = DisplayedPrepared().contacts.stats;
  ImGui::Text("%d frames, %.2f s; turn %.0f deg, %.2f m/s", c.FrameCount(), c.DurationS(),
              motion::TotalHeadingChangeRad(c) * kRadToDeg, motion::MeanRootSpeedMS(c));
  ImGui::Text("whole clip: slide %.1f cm/s, skating %.0f%%", stats.mean_sliding_cm_s, 100.0f * stats.skating_ratio);
  if (prediction_) {
    ImGui::Separator();
    ImGui::Text("%s after a %s transition: %zu samples", prediction_->future_action.c_str(),
                motion::GaitNames()[static_cast<int>(prediction_->transition_gait)].c_str(), prediction_->samples.size());
    ImGui::Text("MDM %.0f ms, AinB-VAE %.0f ms, total %.0f ms", prediction_->mdm_ms, prediction_->vae_ms, prediction_->total_ms);
    // Sample strip: one button per sample, its transition sliding below.
    for (int i = 0; i < static_cast<int>(prediction_->samples.size()); ++i) {
      if (i % 8) ImGui::SameLine();
      char b[16];
      std::snprintf(b, sizeof b, "%d", i + 1);
      const bool chosen = i == session_.chosen_sample;
      if (chosen) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
      if (ImGui::Button(b, ImVec2(30, 0))) {
        session_.chosen_sample = i;
        playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
        RebuildCompare();
        MarkDirty();
      }
      if (chosen) ImGui::PopStyleColor();
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("turn %.0f deg, transition slide %.1f cm/s", prediction_->samples[i].transition_heading_change_deg,
                          prediction_->samples[i].transition_sliding.mean_sliding_cm_s);
    }
    if (ImGui::Checkbox("Show all samples", &session_.show_all_samples)) MarkDirty();
    if (ImGui::BeginTable("samples", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("#");
      ImGui::TableSetupColumn("turn");
      ImGui::TableSetupColumn("dpsi");
      ImGui::TableSetupColumn("slide cm/s");
      ImGui::TableSetupColumn("skate");
      ImGui::TableHeadersRow();
      for (int i = 0; i < static_cast<int>(prediction_->samples.size()); ++i) {
        const ml::PredictedSample& s = prediction_->samples[i];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::Text(i == session_.chosen_sample ? "%d *" : "%d", i + 1);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f", s.turn_deg);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f", s.transition_heading_change_deg);
        ImGui::TableNextColumn();
        ImGui::Text("%.1f", s.transition_sliding.mean_sliding_cm_s);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f%%", 100.0f * s.transition_sliding.skating_ratio);
      }
      ImGui::EndTable();
    }
    ImGui::Separator();
    const char* methods[] = {"none", "interp", "inertialization"};
    int m = session_.compare == "interp" ? 1 : session_.compare == "inertialization" ? 2 : 0;
    if (ImGui::Combo("Compare", &m, methods, 3)) {
      session_.compare = methods[m];
      RebuildCompare();
      MarkDirty();
    }
    if (ImGui::Checkbox("Foot lock", &session_.foot_lock)) {
      ApplyFootLock();
      MarkDirty();
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Hold planted feet where they landed (leg IK after the history; the root stays as generated)");
    const ml::PredictedSample& s = prediction_->samples[session_.chosen_sample];
    const motion::SlidingStats& raw = raw_prediction_->samples[session_.chosen_sample].transition_sliding;
    if (session_.foot_lock)
      ImGui::Text("AinB-VAE transition: %.1f cm/s, skating %.0f%% (raw %.1f cm/s, %.0f%%)", s.transition_sliding.mean_sliding_cm_s,
                  100.0f * s.transition_sliding.skating_ratio, raw.mean_sliding_cm_s, 100.0f * raw.skating_ratio);
    else
      ImGui::Text("AinB-VAE transition (raw): %.1f cm/s, skating %.0f%%", raw.mean_sliding_cm_s, 100.0f * raw.skating_ratio);
    if (compare_.prepared)
      ImGui::Text("%s ghost: %.1f cm/s, skating %.0f%%", compare_.method.c_str(), compare_.sliding.mean_sliding_cm_s,
                  100.0f * compare_.sliding.skating_ratio);
  }
  ImGui::Separator();
  ImGui::Checkbox("Contacts", &overlays_.contacts);
  ImGui::SameLine();
  ImGui::Checkbox("Slide", &overlays_.slide);
  ImGui::SameLine();
  ImGui::Checkbox("Path", &overlays_.trajectory);
  ImGui::Checkbox("Skeleton", &overlays_.skeleton);
  ImGui::SameLine();
  ImGui::Checkbox("Follow", &follow_);
  ImGui::SliderInt("Ghosts", &overlays_.ghost_count, 0, 8);
  MarkWindowOpaque();
  ImGui::End();
}

void Studio::DrawTimeline() {
  const ImGuiIO& io = ImGui::GetIO();
  const float h = 116.0f;
  ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - h), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, h), ImGuiCond_Always);
  ImGui::Begin("Timeline", nullptr, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove);
  const char* play = playback_.State() == PlaybackState::kPlaying ? "Pause" : "Play";
  if (ImGui::Button(play, ImVec2(60, 0))) playback_.TogglePlayPause();
  ImGui::SameLine();
  if (ImGui::Button("Stop")) playback_.Stop();
  ImGui::SameLine();
  if (ImGui::Button("<")) playback_.Step(-1);
  ImGui::SameLine();
  if (ImGui::Button(">")) playback_.Step(1);
  ImGui::SameLine();
  bool loop = playback_.Loop();
  if (ImGui::Checkbox("Loop", &loop)) playback_.SetLoop(loop);
  ImGui::SameLine();
  float speed = playback_.Speed();
  ImGui::SetNextItemWidth(120);
  if (ImGui::SliderFloat("Speed", &speed, 0.1f, 4.0f, "%.2fx")) playback_.SetSpeed(speed);
  ImGui::SameLine();
  const motion::Clip& c = Displayed();
  ImGui::Text("frame %d / %d   %.2f s", playback_.Frame(), c.FrameCount() - 1, playback_.Frame() / c.Fps());
  for (const auto kind : {renderer::SegmentKind::kHistory, renderer::SegmentKind::kTransition, renderer::SegmentKind::kTarget}) {
    ImGui::SameLine();
    ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(ToImColor(renderer::SegmentColor(kind))), "  %s", renderer::SegmentName(kind));
  }

  // The bar: segments, history bracket, foot plants, playhead. Click or drag to scrub.
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float w = ImGui::GetContentRegionAvail().x, bar_h = 26.0f, plant_h = 14.0f;
  ImGui::InvisibleButton("##timeline", ImVec2(w, bar_h + 2 * plant_h + 8));
  const int n = c.FrameCount();
  auto x_of = [&](float frame) { return p0.x + w * frame / std::max(n - 1, 1); };
  if (ImGui::IsItemActive()) {
    const int f = static_cast<int>(std::lround((io.MousePos.x - p0.x) / w * (n - 1)));
    playback_.Seek(std::clamp(f, 0, n - 1));
  }
  const float y0 = p0.y + 4, y1 = y0 + bar_h;
  dl->AddRectFilled(ImVec2(p0.x, y0), ImVec2(p0.x + w, y1), ToImColor(renderer::SegmentColor(renderer::SegmentKind::kPlain)));
  const renderer::PreparedClip& pc = DisplayedPrepared();
  std::vector<renderer::ClipSegment> segs = pc.segments;
  if (display_.empty()) {
    const auto [first, count] = HistoryRange();
    segs = {{renderer::SegmentKind::kHistory, first, count}};
  }
  for (const auto& s : segs)
    dl->AddRectFilled(ImVec2(x_of(s.first), y0), ImVec2(x_of(s.first + s.count - 1) + 1, y1), ToImColor(renderer::SegmentColor(s.kind)));
  // History bracket: the frames the model reads before "now".
  {
    const int first = display_.empty() ? HistoryRange().first : prefix_frames_;
    const int count = display_.empty() ? HistoryRange().second : prediction_->samples[0].history_frames;
    const float xa = x_of(first), xb = x_of(first + count - 1);
    const ImU32 col = IM_COL32(20, 40, 110, 255);
    dl->AddLine(ImVec2(xa, y0 - 3), ImVec2(xb, y0 - 3), col, 2.0f);
    dl->AddLine(ImVec2(xa, y0 - 3), ImVec2(xa, y0 + 6), col, 2.0f);
    dl->AddLine(ImVec2(xb, y0 - 3), ImVec2(xb, y1), col, 2.0f);
  }
  // Foot plants: a tick where a foot's contact starts (left above, right below).
  const auto& contact = pc.contacts.contact;
  for (int side = 0; side < 2; ++side) {
    const float ya = side == 0 ? y1 + 2 : y1 + 2 + plant_h, yb = ya + plant_h - 2;
    for (int f = 0; f < n; ++f) {
      auto planted = [&](int frame) {
        return contact[frame * 4 + 2 * side] || contact[frame * 4 + 2 * side + 1];  // ankle or toe of that side
      };
      if (planted(f) && (f == 0 || !planted(f - 1)))
        dl->AddTriangleFilled(ImVec2(x_of(f), ya), ImVec2(x_of(f) - 4, yb), ImVec2(x_of(f) + 4, yb),
                              side == 0 ? IM_COL32(40, 120, 60, 255) : IM_COL32(140, 60, 40, 255));
    }
  }
  dl->AddText(ImVec2(p0.x + 2, y1 + 1), IM_COL32(40, 40, 40, 200), "L");
  dl->AddText(ImVec2(p0.x + 2, y1 + 1 + plant_h), IM_COL32(40, 40, 40, 200), "R");
  const float xp = x_of(static_cast<float>(playback_.Frame()));
  dl->AddLine(ImVec2(xp, y0 - 4), ImVec2(xp, y1 + 2 * plant_h + 4), IM_COL32(200, 20, 20, 255), 2.0f);
  MarkWindowOpaque();
  ImGui::End();
}

void Studio::DrawPrompts() {
  if (prompt_.open_requested) {
    ImGui::OpenPopup("Path");
    prompt_.open_requested = false;
  }
  if (ImGui::BeginPopupModal("Path", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    const char* what[] = {"", "Open clip (BVH, AMASS .npz, .glb)", "Open session (.json)", "Save session (.json)",
                          "Export glTF binary (.glb)", "Export BVH", "Screenshot (.png)", "Filmstrip (.png)"};
    ImGui::TextUnformatted(what[static_cast<int>(prompt_.purpose)]);
    ImGui::SetNextItemWidth(480);
    const bool enter = ImGui::InputText("##path", prompt_.path, sizeof prompt_.path, ImGuiInputTextFlags_EnterReturnsTrue);
    if (prompt_.purpose == PathPrompt::Purpose::kExportGlb) ImGui::Checkbox("One animation per segment", &prompt_.per_segment);
    if (ImGui::Button("OK", ImVec2(100, 0)) || enter) {
      const std::string p = prompt_.path;
      try {
        switch (prompt_.purpose) {
          case PathPrompt::Purpose::kOpenClip: LoadSource(p); break;
          case PathPrompt::Purpose::kOpenSession: OpenSession(p); break;
          case PathPrompt::Purpose::kSaveSession: SaveSessionTo(p); break;
          case PathPrompt::Purpose::kExportGlb: ExportGlb(p, prompt_.per_segment); break;
          case PathPrompt::Purpose::kExportBvh: ExportBvh(p); break;
          case PathPrompt::Purpose::kScreenshot: pending_screenshot_ = p; break;
          case PathPrompt::Purpose::kFilmstrip: pending_filmstrip_ = p; break;
          case PathPrompt::Purpose::kNone: break;
        }
      } catch (const std::exception& e) {
        ShowError(e.what());
      }
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel", ImVec2(100, 0))) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  if (quit_prompt_) ImGui::OpenPopup("Unsaved changes");
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextUnformatted("The session has unsaved changes.");
    if (ImGui::Button("Save and quit")) {
      try {
        SaveSessionTo(session_path_.empty() ? "session.json" : session_path_);
        quit_ = true;
      } catch (const std::exception& e) {
        ShowError(e.what());
      }
      quit_prompt_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Quit without saving")) {
      quit_ = true;
      quit_prompt_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) {
      quit_prompt_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

void Studio::DrawMessages() {
  const ImGuiIO& io = ImGui::GetIO();
  if (!errors_.empty()) {
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, 40), ImGuiCond_Always, ImVec2(0.5f, 0.0f));
    ImGui::Begin("Error", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::PushTextWrapPos(560);
    ImGui::TextUnformatted(errors_.front().c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::Button("Dismiss")) errors_.erase(errors_.begin());
    ImGui::End();
  }
  if (restore_prompt_) {
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, 120), ImGuiCond_Always, ImVec2(0.5f, 0.0f));
    ImGui::Begin("Restore", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::TextUnformatted("The last session did not close cleanly. Restore it?");
    if (ImGui::Button("Restore")) {
      try {
        OpenSession(AutosavePath());
        session_path_.clear();
        dirty_ = true;
      } catch (const std::exception& e) {
        ShowError(e.what());
      }
      restore_prompt_ = false;
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard")) restore_prompt_ = false;
    ImGui::End();
  }
  if (show_help_) {
    ImGui::Begin("Shortcuts", &show_help_, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::TextUnformatted(
        "Space        play / pause\n"
        "Left/Right   step one frame (Shift: 10)\n"
        "Home/End     first / last frame\n"
        "P            predict (restarts a running one)\n"
        "Esc          cancel the prediction\n"
        "T            new transitions, same targets\n"
        "N            now = playhead (before predicting)\n"
        "1..9         choose a sample\n"
        "Ctrl+O       open a clip\n"
        "Ctrl+S       save the session\n"
        "Ctrl+E       export glTF\n"
        "F1           this window\n"
        "Mouse        left drag orbit, right drag pan, wheel zoom,\n"
        "             Ctrl + left drag places the target on the ground");
    ImGui::End();
  }
}

void Studio::HandleShortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto pressed = [](int glfw_key) { return ImGui::IsKeyPressed(glfw_key, false); };
  auto ask = [&](PathPrompt::Purpose p, const char* def) {
    prompt_.purpose = p;
    std::snprintf(prompt_.path, sizeof prompt_.path, "%s", def);
    prompt_.open_requested = true;
  };
  if (io.KeyCtrl) {
    if (pressed(GLFW_KEY_O)) ask(PathPrompt::Purpose::kOpenClip, "");
    if (pressed(GLFW_KEY_E)) ask(PathPrompt::Purpose::kExportGlb, "prediction.glb");
    if (pressed(GLFW_KEY_S)) {
      if (session_path_.empty()) ask(PathPrompt::Purpose::kSaveSession, "session.json");
      else SaveSessionTo(session_path_);
    }
    return;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) playback_.TogglePlayPause();
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) playback_.Step(io.KeyShift ? -10 : -1);
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) playback_.Step(io.KeyShift ? 10 : 1);
  if (pressed(GLFW_KEY_HOME)) playback_.Seek(0);
  if (pressed(GLFW_KEY_END)) playback_.Seek(playback_.FrameCount() - 1);
  if (pressed(GLFW_KEY_F1)) show_help_ = !show_help_;
  if (pressed(GLFW_KEY_ESCAPE)) worker_->Cancel();
  if (pressed(GLFW_KEY_P)) {
    try {
      StartPredict();
    } catch (const std::exception& e) {
      ShowError(e.what());
    }
  }
  if (pressed(GLFW_KEY_T) && prediction_) StartRetransition(session_.transition_gait);
  if (pressed(GLFW_KEY_N) && display_.empty()) session_.history_end_frame = std::max(playback_.Frame(), 4), MarkDirty();
  for (int k = 0; k < 9; ++k)
    if (pressed(GLFW_KEY_1 + k) && prediction_ && k < static_cast<int>(prediction_->samples.size())) {
      session_.chosen_sample = k;
      playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
      RebuildCompare();
    }
}

void Studio::HandleViewport() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  if (io.KeyCtrl && ImGui::IsMouseDown(ImGuiMouseButton_Left) && display_.empty()) {
    // The ground point under the mouse becomes the target's start.
    const int w = surface_->Width(), h = surface_->Height();
    const glm::mat4 inv = glm::inverse(camera_.ViewProjection(static_cast<float>(w) / h));
    const float x = 2.0f * io.MousePos.x / w - 1.0f, y = 1.0f - 2.0f * io.MousePos.y / h;
    glm::vec4 a = inv * glm::vec4(x, y, -1.0f, 1.0f), b = inv * glm::vec4(x, y, 1.0f, 1.0f);
    const glm::vec3 pa = glm::vec3(a) / a.w, pb = glm::vec3(b) / b.w;
    if (std::fabs(pb.y - pa.y) > 1e-6f) {
      const float t = -pa.y / (pb.y - pa.y);
      if (t > 0.0f) {
        const glm::vec3 g = pa + t * (pb - pa);
        const auto [first, count] = HistoryRange();
        const int last = first + count - 1;
        const glm::vec3 p = source_->RootTranslation(last);
        const float yaw = motion::RootHeadingRad(*source_, last);
        const glm::vec2 d(g.x - p.x, g.z - p.z);
        // Placement puts the target along yaw + turn / 2 (predictor.h).
        const float dir = std::atan2(d.x, d.y);
        session_.turn_deg = std::clamp(2.0f * motion::WrapAngle(dir - yaw) * kRadToDeg, -180.0f, 180.0f);
        session_.random_turn = false;
        session_.auto_distance = false;
        session_.distance_m = std::min(glm::length(d), 8.0f);
        MarkDirty();
      }
    }
    return;
  }
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) camera_.Orbit(-io.MouseDelta.x * 0.008f, io.MouseDelta.y * 0.008f);
  if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) {
    follow_ = false;
    camera_.Pan(-io.MouseDelta.x * 0.0015f, io.MouseDelta.y * 0.0015f);
  }
  if (io.MouseWheel != 0.0f) camera_.Zoom(std::pow(1.1f, io.MouseWheel));
}

void Studio::AddPlacementArrow(renderer::Scene& scene) const {
  const auto [first, count] = HistoryRange();
  const int last = first + count - 1;
  const glm::vec3 p = source_->RootTranslation(last);
  const float yaw = motion::RootHeadingRad(*source_, last);
  const float turn = (session_.random_turn ? 0.0f : session_.turn_deg) / kRadToDeg;
  const float dist = session_.auto_distance ? ml::GaitSpeedMS(GaitOrThrow(session_.gait)) * 41.0f / 30.0f : session_.distance_m;
  const float dir = yaw + 0.5f * turn;
  const glm::vec3 start(p.x, 0.02f, p.z);
  const glm::vec3 end(p.x + dist * std::sin(dir), 0.02f, p.z + dist * std::cos(dir));
  const glm::vec4 col(0.9f, 0.35f, 0.05f, 1.0f);
  scene.lines.push_back({start, col});
  scene.lines.push_back({end, col});
  // The target's heading at its start: an arrow head.
  const float head = yaw + turn;
  const glm::vec3 f(std::sin(head), 0.0f, std::cos(head)), r(f.z, 0.0f, -f.x);
  const glm::vec3 tip = end + 0.35f * f;
  scene.overlay_triangles.push_back({tip, col});
  scene.overlay_triangles.push_back({end + 0.12f * r, col});
  scene.overlay_triangles.push_back({end - 0.12f * r, col});
  scene.lines.push_back({end, col});
  scene.lines.push_back({tip, col});
}

void Studio::BuildScene(renderer::Scene& scene) {
  const int frame = playback_.Frame();
  std::vector<const renderer::PreparedClip*> drawn;
  if (display_.empty()) {
    // Before predicting: the source with its history window tinted.
    const auto [first, count] = HistoryRange();
    source_prepared_->segments = {{renderer::SegmentKind::kHistory, first, count}};
    renderer::AddFrame(scene, *source_prepared_, frame, overlays_, bodies_);
    drawn.push_back(source_prepared_.get());
    if (show_placement_) AddPlacementArrow(scene);
  } else {
    const int chosen = session_.chosen_sample;
    renderer::AddFrame(scene, *display_[chosen].prepared, frame, overlays_, bodies_);
    drawn.push_back(display_[chosen].prepared.get());
    if (session_.show_all_samples) {
      renderer::OverlayOptions plain;
      const size_t captions = scene.captions.size();
      for (int i = 0; i < static_cast<int>(display_.size()); ++i)
        if (i != chosen) renderer::AddFrame(scene, *display_[i].ghost, frame, plain, bodies_);
      scene.captions.resize(captions);  // the chosen sample's caption only
    }
    if (compare_.prepared) {
      renderer::OverlayOptions ov = overlays_;
      ov.ghost_count = 0;
      const size_t captions = scene.captions.size();
      renderer::AddFrame(scene, *compare_.prepared, frame, ov, bodies_);
      for (size_t i = captions; i < scene.captions.size(); ++i) scene.captions[i] = compare_.method + " (ghost): " + scene.captions[i];
    }
  }
  renderer::FinishScene(scene, drawn, overlays_);
  if (follow_) {
    const renderer::PreparedClip& pc = DisplayedPrepared();
    const int f = std::clamp(frame, 0, pc.clip->FrameCount() - 1);
    const glm::vec3 root = pc.positions_m[static_cast<size_t>(f) * pc.clip->JointCount()];
    camera_.Follow(glm::vec3(root.x, 0.85f, root.z));
  }
}

// ------------------------------------------------------------ scripted mode

bool Studio::StepScript() {
  if (script_wait_frames_ > 0) {
    --script_wait_frames_;
    return true;
  }
  if (script_waiting_) {
    if (worker_->Busy()) return true;
    script_waiting_ = false;
  }
  while (script_pos_ < script_.size()) {
    const ScriptCommand& c = script_[script_pos_++];
    RunCommand(c);
    if (script_wait_frames_ > 0 || script_waiting_ || quit_) return true;
  }
  return false;
}

void Studio::RunCommand(const ScriptCommand& c) {
  const std::string where = opt_.script + ":" + std::to_string(c.line) + ": ";
  auto arg_int = [&](size_t i) {
    try {
      return std::stoi(c.args.at(i));
    } catch (const std::exception&) {
      throw motion::Error(where + "'" + c.verb + "' expects a number, got '" + c.args.at(i) + "'");
    }
  };
  auto arg_float = [&](size_t i) {
    try {
      return std::stof(c.args.at(i));
    } catch (const std::exception&) {
      throw motion::Error(where + "'" + c.verb + "' expects a number, got '" + c.args.at(i) + "'");
    }
  };
  std::printf("script:%d: %s", c.line, c.verb.c_str());
  for (const auto& a : c.args) std::printf(" %s", a.c_str());
  std::printf("\n");
  const std::string& v = c.verb;
  if (v == "load") LoadSource(c.args[0]);
  else if (v == "now") session_.history_end_frame = arg_int(0);
  else if (v == "history") session_.history_frames = std::max(arg_int(0), 5);
  else if (v == "set") {
    const std::string& k = c.args[0];
    const std::string& val = c.args[1];
    if (k == "action") {
      if (std::find(actions_.begin(), actions_.end(), val) == actions_.end())
        throw motion::Error(where + "the model has no action '" + val + "'");
      session_.action = val;
    } else if (k == "gait") session_.gait = motion::GaitNames()[static_cast<int>(GaitOrThrow(val))];
    else if (k == "samples") session_.samples = std::clamp(arg_int(1), 1, 32);
    else if (k == "seed") session_.seed = static_cast<uint64_t>(std::max(arg_int(1), 0));
    else if (k == "steps") session_.diffusion_steps = std::clamp(arg_int(1), 1, 1000);
    else if (k == "guidance") {
      session_.auto_guidance = val == "auto";
      if (!session_.auto_guidance) session_.guidance = std::clamp(arg_float(1), 0.0f, 10.0f);
    }
    else if (k == "turn") {
      session_.random_turn = val == "random";
      if (!session_.random_turn) session_.turn_deg = std::clamp(arg_float(1), -180.0f, 180.0f);
    } else if (k == "distance") {
      session_.auto_distance = val == "auto";
      if (!session_.auto_distance) session_.distance_m = std::clamp(arg_float(1), 0.0f, 20.0f);
    } else if (k == "sampler") session_.use_sampler = val == "on";
    else if (k == "foot_lock") {
      if (val != "on" && val != "off") throw motion::Error(where + "foot_lock is on or off (got '" + val + "')");
      session_.foot_lock = val == "on";
      ApplyFootLock();
    }
    else throw motion::Error(where + "unknown setting '" + k + "'");
    MarkDirty();
  } else if (v == "predict") StartPredict();
  else if (v == "wait") script_waiting_ = true, PollWorker();
  else if (v == "cancel") worker_->Cancel();
  else if (v == "retransition") StartRetransition(c.args.empty() ? "" : c.args[0]);
  else if (v == "chain") StartChain(c.args[0], c.args[1]);
  else if (v == "select") {
    if (!prediction_) throw motion::Error(where + "no prediction to select from");
    session_.chosen_sample = std::clamp(arg_int(0), 0, static_cast<int>(prediction_->samples.size()) - 1);
    playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
    RebuildCompare();
  } else if (v == "show_all") session_.show_all_samples = c.args[0] == "on";
  else if (v == "compare") {
    motion::ParseTransitionMethod(c.args[0] == "none" ? "interp" : c.args[0]);  // validates
    session_.compare = c.args[0];
    RebuildCompare();
  } else if (v == "seek") {
    playback_.Seek(arg_int(0));
    playback_.Pause();
  } else if (v == "play") playback_.Play();
  else if (v == "pause") playback_.Pause();
  else if (v == "frames") script_wait_frames_ = std::max(arg_int(0), 0);
  else if (v == "export_glb") ExportGlb(c.args[0], c.args.size() > 1 && c.args[1] == "segments");
  else if (v == "export_bvh") ExportBvh(c.args[0]);
  else if (v == "screenshot") pending_screenshot_ = c.args[0], script_wait_frames_ = 1;
  else if (v == "filmstrip") WriteFilmstrip(c.args[0]);
  else if (v == "save") SaveSessionTo(c.args[0]);
  else if (v == "open") OpenSession(c.args[0]);
  else if (v == "expect_samples") {
    const int want = arg_int(0), got = prediction_ ? static_cast<int>(prediction_->samples.size()) : 0;
    if (want != got) throw motion::Error(where + "expected " + std::to_string(want) + " samples, have " + std::to_string(got));
  } else if (v == "expect_state") {
    const std::string got = prediction_ ? "done" : worker_->State() == JobState::kFailed ? "failed" : "idle";
    if (got != c.args[0]) throw motion::Error(where + "expected state " + c.args[0] + ", have " + got);
  } else if (v == "quit") quit_ = true;
}

// --------------------------------------------------------------------- run

int Studio::Run() {
  offscreen_ = opt_.headless || !renderer::DisplayAvailable();
  surface_ = offscreen_ ? renderer::CreateOffscreenSurface(opt_.width, opt_.height)
                        : renderer::CreateWindowSurface(opt_.width, opt_.height, "AinB Studio");
  if (!offscreen_) glfwSetDropCallback(surface_->Window(), OnDrop);
  gl_ = std::make_unique<renderer::GlRenderer>();
  // The worker leaves a core to the UI and the rasteriser.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ml::SetThreads(opt_.threads > 0 ? opt_.threads : std::max(1, cores - 1));
  worker_ = std::make_unique<JobWorker<JobOutput>>();
  recent_ = LoadRecentFiles();
  if (!opt_.script.empty()) script_ = ReadScriptFile(opt_.script);  // a bad script fails before any window opens

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  ImGui::StyleColorsLight();
  if (!offscreen_) ImGui_ImplGlfw_InitForOpenGL(surface_->Window(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  LoadModels();
  std::error_code ec;
  const bool had_autosave = opt_.autosave && std::filesystem::exists(AutosavePath(), ec);
  try {
    if (!opt_.session.empty()) OpenSession(opt_.session);
    else LoadSource(opt_.clip);
  } catch (const std::exception& e) {
    if (!source_) {
      // Nothing loaded yet: start on the built-in clip and say why.
      LoadSource("builtin");
    }
    ShowError(e.what());
    if (!opt_.script.empty()) throw;
  }
  dirty_ = false;
  restore_prompt_ = had_autosave && opt_.session.empty() && opt_.script.empty() && !offscreen_;
  if (opt_.seek >= 0) {
    playback_.Seek(opt_.seek);
    playback_.Pause();
  }
  overlays_.contacts = overlays_.slide = true;
  const int frames_to_run = opt_.exit_after > 0 ? opt_.exit_after : (offscreen_ && script_.empty() ? 2 : -1);
  double last_time = offscreen_ ? 0.0 : glfwGetTime();
  bool script_done = script_.empty();

  for (int tick = 0; !quit_ && (frames_to_run < 0 || tick < frames_to_run); ++tick) {
    const auto t_frame = Clock::now();
    if (surface_->PollShouldClose()) {
      if (dirty_ && !offscreen_ && script_.empty()) {
        glfwSetWindowShouldClose(surface_->Window(), GLFW_FALSE);
        quit_prompt_ = true;
      } else {
        break;
      }
    }
    const double now = offscreen_ ? tick / 60.0 : glfwGetTime();
    playback_.Advance(now - last_time);
    last_time = now;
    PollWorker();
    if (!script_done) {
      try {
        script_done = !StepScript();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ainb-studio: script error: %s\n", e.what());
        exit_code_ = 1;
        break;
      }
      if (script_done && frames_to_run < 0) quit_ = true;
    }
    if (!g_dropped_path.empty()) {
      try {
        if (motion::FileExtension(g_dropped_path) == ".json") OpenSession(g_dropped_path);
        else LoadSource(g_dropped_path);
      } catch (const std::exception& e) {
        ShowError(e.what());  // the previous clip stays loaded
      }
      g_dropped_path.clear();
    }
    if (offscreen_) {
      io.DisplaySize = ImVec2(static_cast<float>(surface_->Width()), static_cast<float>(surface_->Height()));
      io.DeltaTime = 1.0f / 60.0f;
    } else {
      ImGui_ImplGlfw_NewFrame();
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();
    HandleViewport();
    HandleShortcuts();
    renderer::Scene scene;
    BuildScene(scene);
    ui_opaque_px_.clear();
    DrawMenu();
    DrawPredictPanel();
    DrawInspectPanel();
    DrawTimeline();
    DrawPrompts();
    DrawMessages();
    // Legend, colour bar and captions in the viewport between the panels.
    const float W = static_cast<float>(surface_->Width()), H = static_cast<float>(surface_->Height());
    renderer::DrawAnnotations(scene, renderer::AnnotationArea{345.0f, 24.0f, std::max(W - 345.0f - 320.0f, 240.0f), H - 24.0f - 118.0f});
    scene.ui_occluders_px = ui_opaque_px_;
    ImGui::Render();
    gl_->Render(scene, camera_, surface_->Width(), surface_->Height());
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    const bool last = frames_to_run > 0 && tick == frames_to_run - 1;
    if (!opt_.stats.empty()) {
      glFinish();  // count the rasteriser's work, not just its queueing
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t_frame).count();
      if (tick == 0) first_frame_ms_ = ms;  // builds the body mesh and compiles shaders
      else (worker_->Busy() ? frame_ms_busy_ : frame_ms_).push_back(ms);
    }
    if (!pending_screenshot_.empty() || (last && !opt_.screenshot.empty())) {
      const std::string path = pending_screenshot_.empty() ? opt_.screenshot : pending_screenshot_;
      glFinish();
      try {
        renderer::WritePng(path, surface_->Width(), surface_->Height(), surface_->ReadPixelsRgba());
        std::printf("wrote %s (%s)\n", path.c_str(), surface_->GlDescription().c_str());
      } catch (const std::exception& e) {
        ShowError(e.what());
        if (!script_.empty()) exit_code_ = 1;
      }
      pending_screenshot_.clear();
    }
    surface_->Present();
    if (!pending_filmstrip_.empty()) {
      try {
        WriteFilmstrip(pending_filmstrip_);
      } catch (const std::exception& e) {
        ShowError(e.what());
      }
      pending_filmstrip_.clear();
    }
    if (opt_.autosave && dirty_ && Clock::now() - last_autosave_ > std::chrono::seconds(10)) {
      try {
        std::filesystem::create_directories(StateDir(), ec);
        StudioSession s = session_;
        s.has_prediction = prediction_.has_value();
        SaveSession(AutosavePath(), s);
      } catch (const std::exception&) {
        // Autosave is best effort; the user's explicit saves report errors.
      }
      last_autosave_ = Clock::now();
    }
    // The last script command may have started a job ("predict" then "quit" is not useful, but safe).
  }
  worker_->Cancel();
  ImGui_ImplOpenGL3_Shutdown();
  if (!offscreen_) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (exit_code_ == 0) {
    if (!opt_.glb.empty()) ExportGlb(opt_.glb, false);
    if (!opt_.bvh.empty()) ExportBvh(opt_.bvh);
  }
  if (!opt_.stats.empty()) {
    auto summary = [](std::vector<double> v) {
      nlohmann::json j = {{"frames", v.size()}};
      if (v.empty()) return j;
      std::sort(v.begin(), v.end());
      double sum = 0;
      for (double x : v) sum += x;
      j["mean_ms"] = sum / v.size();
      j["p95_ms"] = v[std::min(v.size() - 1, static_cast<size_t>(0.95 * v.size()))];
      j["max_ms"] = v.back();
      return j;
    };
    nlohmann::json j = {{"gl", surface_->GlDescription()},
                        {"width", surface_->Width()},
                        {"height", surface_->Height()},
                        {"idle", summary(frame_ms_)},
                        {"while_predicting", summary(frame_ms_busy_)},
                        {"first_frame_ms", first_frame_ms_},
                        {"samples_loaded", prediction_ ? prediction_->samples.size() : 0}};
    motion::WriteFileAtomic(opt_.stats, j.dump(2) + "\n");
    std::printf("wrote %s\n", opt_.stats.c_str());
  }
  // A clean exit leaves no autosave to restore.
  if (opt_.autosave && exit_code_ == 0) std::filesystem::remove(AutosavePath(), ec);
  return exit_code_;
}

}  // namespace

int RunStudio(const StudioOptions& options) {
  Studio studio(options);
  return studio.Run();
}

}  // namespace ainb::studio
