#include "app/studio/studio_app.h"
#include "motion/file_util.h"

#include "app/studio/studio.h"

namespace ainb::studio {
namespace detail {

// Studio: the shell (window, ImGui, frame loop) over the document, the jobs
// and the script runner (see studio.h).

void Studio::Init() {
  offscreen_ = opt_.headless || !renderer::DisplayAvailable();
  surface_ = offscreen_ ? renderer::CreateOffscreenSurface(opt_.width, opt_.height)
                        : renderer::CreateWindowSurface(opt_.width, opt_.height, "AinB Studio");
  if (!offscreen_) glfwSetDropCallback(surface_->Window(), OnDrop);
  gl_ = std::make_unique<renderer::GlRenderer>();
  // The worker leaves a core to the UI and the rasteriser.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ml::SetThreads(opt_.threads > 0 ? opt_.threads : std::max(1, cores - 1));
  recent_ = LoadRecentFiles();
  if (!opt_.script.empty())  // a bad script fails before any window opens
    script_ = std::make_unique<ScriptRunner>(opt_.script, ReadScriptFile(opt_.script), doc_, *jobs_, *this);
  script_done_ = !script_;

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  ImGui::StyleColorsLight();
  if (!offscreen_) ImGui_ImplGlfw_InitForOpenGL(surface_->Window(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  if (!jobs_->HasModels()) ShowError(jobs_->Status());
  std::error_code ec;
  const bool had_autosave = opt_.autosave && std::filesystem::exists(AutosavePath(), ec);
  try {
    if (!opt_.session.empty()) jobs_->Open(doc_, opt_.session);
    else jobs_->Load(doc_, opt_.clip);
  } catch (const std::exception& e) {
    // Nothing else loaded: the built-in clip stays, and the error says why.
    ShowError(e.what());
    // Unattended runs (a script, offscreen, or exports on exit) must not go
    // on with the built-in clip in place of the one asked for.
    if (script_ || offscreen_ || !opt_.glb.empty() || !opt_.bvh.empty() || !opt_.screenshot.empty()) throw;
  }
  recent_ = LoadRecentFiles();
  doc_.MarkClean();
  restore_prompt_ = had_autosave && opt_.session.empty() && !script_ && !offscreen_;
  if (opt_.seek >= 0) {
    doc_.GetPlayback().Seek(opt_.seek);
    doc_.GetPlayback().Pause();
  }
  overlays_.contacts = overlays_.slide = true;
  last_time_ = offscreen_ ? 0.0 : glfwGetTime();
}

void Studio::PlacementChanged() {
  if (!doc_.CanPlaceTarget() || !jobs_->HasModels()) return;
  Try([&] { jobs_->StartPlaceTarget(doc_); });
}

bool Studio::Frame(int tick, int frames_to_run) {
  const auto t_frame = Clock::now();
  if (surface_->PollShouldClose()) {
    if (!doc_.Dirty() || offscreen_ || script_) return false;
    glfwSetWindowShouldClose(surface_->Window(), GLFW_FALSE);
    quit_prompt_ = true;
  }
  const double now = offscreen_ ? tick / 60.0 : glfwGetTime();
  doc_.GetPlayback().Advance(now - last_time_);
  last_time_ = now;
  if (auto failed = jobs_->Poll(doc_)) ShowError("prediction failed: " + *failed);
  if (!script_done_) {
    try {
      script_done_ = !script_->Step();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ainb-studio: script error: %s\n", motion::PrintableText(e.what()).c_str());
      exit_code_ = 1;
      return false;
    }
    if (script_->QuitRequested() || (script_done_ && frames_to_run < 0)) quit_ = true;
  }
  if (!g_dropped_path.empty()) {
    const std::string dropped = g_dropped_path;
    g_dropped_path.clear();
    Try([&] {  // the previous clip stays loaded on failure
      if (motion::FileExtension(dropped) == ".json") jobs_->Open(doc_, dropped);
      else jobs_->Load(doc_, dropped);
      recent_ = LoadRecentFiles();
    });
  }
  ImGuiIO& io = ImGui::GetIO();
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
    else (jobs_->Busy() ? frame_ms_busy_ : frame_ms_).push_back(ms);
  }
  if (!pending_screenshot_.empty() || (last && !opt_.screenshot.empty())) {
    const std::string path = pending_screenshot_.empty() ? opt_.screenshot : pending_screenshot_;
    glFinish();
    try {
      renderer::WritePng(path, surface_->Width(), surface_->Height(), surface_->ReadPixelsRgba());
      std::printf("wrote %s (%s)\n", path.c_str(), surface_->GlDescription().c_str());
    } catch (const std::exception& e) {
      ShowError(e.what());
      if (script_ || offscreen_) {  // unattended: say it where someone reads it
        std::fprintf(stderr, "ainb-studio: error: %s\n", motion::PrintableText(e.what()).c_str());
        exit_code_ = 1;
      }
    }
    pending_screenshot_.clear();
  }
  surface_->Present();
  if (!pending_filmstrip_.empty()) {
    Try([&] { WriteFilmstrip(pending_filmstrip_); });
    pending_filmstrip_.clear();
  }
  Autosave();
  return !quit_;
}

void Studio::Autosave() {
  if (!opt_.autosave || !doc_.Dirty() || !AutosavePolicy{restore_prompt_}.MayWrite() ||
      Clock::now() - last_autosave_ <= std::chrono::seconds(10))
    return;
  try {
    std::error_code ec;
    std::filesystem::create_directories(StateDir(), ec);
    SaveSession(AutosavePath(), doc_.SessionToSave());
  } catch (const std::exception&) {
    // Autosave is best effort; the user's explicit saves report errors.
  }
  last_autosave_ = Clock::now();
}

void Studio::WriteFilmstrip(const std::string& path) {
  renderer::Scene scene;
  const renderer::PreparedClip& pc = doc_.DisplayedPrepared();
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

void Studio::Shutdown() {
  jobs_->Cancel();
  ImGui_ImplOpenGL3_Shutdown();
  if (!offscreen_) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (exit_code_ == 0) {
    if (!opt_.glb.empty()) doc_.ExportGlb(opt_.glb, false, bodies_);
    if (!opt_.bvh.empty()) doc_.ExportBvh(opt_.bvh);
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
                        {"samples_loaded", doc_.HasPrediction() ? doc_.Prediction().samples.size() : 0}};
    motion::WriteFileAtomic(opt_.stats, motion::JsonText(j) + "\n");
    std::printf("wrote %s\n", opt_.stats.c_str());
  }
  // A clean exit leaves no autosave to restore, unless its restore is still
  // being offered (unanswered).
  std::error_code ec;
  if (opt_.autosave && AutosavePolicy{restore_prompt_}.MayRemoveOnExit(exit_code_ == 0)) std::filesystem::remove(AutosavePath(), ec);
}

int Studio::Run() {
  jobs_ = PredictionJobs::Load(opt_.model_dir, opt_.mdm, opt_.vae, opt_.sampler);
  Init();
  const int frames_to_run = opt_.exit_after > 0 ? opt_.exit_after : (offscreen_ && !script_ ? 2 : -1);
  for (int tick = 0; frames_to_run < 0 || tick < frames_to_run; ++tick)
    if (!Frame(tick, frames_to_run)) break;
  Shutdown();
  return exit_code_;
}

}  // namespace detail

int RunStudio(const StudioOptions& options) {
  detail::Studio studio(options);
  return studio.Run();
}

}  // namespace ainb::studio
