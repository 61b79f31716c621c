#include "app/studio/studio_app.h"
#include "motion/file_util.h"

#include "app/studio/studio.h"

namespace ainb::studio {
namespace detail {

// Studio: the script interpreter and the frame loop (see studio.h).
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
    // `wait` lets a failure surface at the command after it (so that
    // `wait` + `expect_state failed` accepts it however fast the job fails).
    if (job_failure_ && c.verb != "expect_state" && c.verb != "wait")
      throw motion::Error(opt_.script + ":" + std::to_string(c.line) + ": the last job failed: " + *job_failure_);
    RunCommand(c);
    if (script_wait_frames_ > 0 || script_waiting_ || quit_) return true;
  }
  if (job_failure_) throw motion::Error(opt_.script + ": the last job failed: " + *job_failure_);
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
  // A setting's value, refused (not clamped) outside its range (NaN too).
  auto in_range = [&](const auto& range, auto value, const char* name, size_t arg) {
    if (!range.Contains(value))
      throw motion::Error(where + name + " must be " + range.Text() + " (got '" + c.args.at(arg) + "')");
    return value;
  };
  std::printf("script:%d: %s", c.line, c.verb.c_str());
  for (const auto& a : c.args) std::printf(" %s", a.c_str());
  std::printf("\n");
  const std::string& v = c.verb;
  if (v == "load") LoadSource(c.args[0]);
  else if (v == "now") session_.history_end_frame = arg_int(0);
  else if (v == "history") session_.history_frames = in_range(kHistoryFramesRange, arg_int(0), "history", 0);
  else if (v == "set") {
    const std::string& k = c.args[0];
    const std::string& val = c.args[1];
    if (k == "action") {
      if (std::find(actions_.begin(), actions_.end(), val) == actions_.end())
        throw motion::Error(where + "the model has no action '" + val + "'");
      session_.action = val;
    } else if (k == "gait") session_.gait = motion::GaitNames()[static_cast<int>(GaitOrThrow(val))];
    else if (k == "samples") session_.samples = in_range(kSamplesRange, arg_int(1), "samples", 1);
    else if (k == "seed") session_.seed = static_cast<uint64_t>(std::max(arg_int(1), 0));
    else if (k == "steps") session_.diffusion_steps = in_range(kStepsRange, arg_int(1), "steps", 1);
    else if (k == "guidance") {
      session_.auto_guidance = val == "auto";
      if (!session_.auto_guidance) session_.guidance = in_range(kGuidanceRange, arg_float(1), "guidance", 1);
    }
    else if (k == "turn") {
      session_.random_turn = val == "random";
      if (!session_.random_turn) session_.turn_deg = in_range(kTurnRange, arg_float(1), "turn", 1);
    } else if (k == "distance") {
      session_.auto_distance = val == "auto";
      if (!session_.auto_distance) session_.distance_m = in_range(kDistanceRange, arg_float(1), "distance", 1);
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
    const std::string got = job_failure_ || worker_->State() == JobState::kFailed ? "failed" : prediction_ ? "done" : "idle";
    if (got != c.args[0])
      throw motion::Error(where + "expected state " + c.args[0] + ", have " + got + (job_failure_ ? " (" + *job_failure_ + ")" : ""));
    job_failure_.reset();  // seen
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
    // Unattended runs (a script, offscreen, or exports on exit) must not go
    // on with the built-in clip in place of the one asked for.
    if (!opt_.script.empty() || offscreen_ || !opt_.glb.empty() || !opt_.bvh.empty() || !opt_.screenshot.empty()) throw;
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
        std::fprintf(stderr, "ainb-studio: script error: %s\n", motion::PrintableText(e.what()).c_str());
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
        if (!script_.empty() || offscreen_) {  // unattended: say it where someone reads it
          std::fprintf(stderr, "ainb-studio: error: %s\n", motion::PrintableText(e.what()).c_str());
          exit_code_ = 1;
        }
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
    if (opt_.autosave && dirty_ && AutosavePolicy{restore_prompt_}.MayWrite() &&
        Clock::now() - last_autosave_ > std::chrono::seconds(10)) {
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
    motion::WriteFileAtomic(opt_.stats, motion::JsonText(j) + "\n");
    std::printf("wrote %s\n", opt_.stats.c_str());
  }
  // A clean exit leaves no autosave to restore, unless its restore is still
  // being offered (unanswered).
  if (opt_.autosave && AutosavePolicy{restore_prompt_}.MayRemoveOnExit(exit_code_ == 0)) std::filesystem::remove(AutosavePath(), ec);
  return exit_code_;
}

}  // namespace detail

int RunStudio(const StudioOptions& options) {
  detail::Studio studio(options);
  return studio.Run();
}

}  // namespace ainb::studio
