// Studio: the ImGui panels, timeline, prompts, messages, shortcuts, the
// viewport and the scene (see studio.h).
#include "app/studio/studio.h"

namespace ainb::studio::detail {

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
  if (ImGui::SliderInt("History", &session_.history_frames, kHistoryFramesRange.lo, kHistoryFramesRange.hi, "%d frames",
                       ImGuiSliderFlags_Logarithmic)) MarkDirty();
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
  if (ImGui::SliderInt("Samples", &session_.samples, kSamplesRange.lo, kSamplesRange.hi)) MarkDirty();
  int seed = static_cast<int>(session_.seed);
  if (ImGui::InputInt("Seed", &seed)) {
    session_.seed = static_cast<uint64_t>(std::max(seed, 0));
    MarkDirty();
  }
  if (ImGui::SliderInt("Steps", &session_.diffusion_steps, kStepsRange.lo, kStepsRange.hi, "%d DDIM", ImGuiSliderFlags_Logarithmic)) MarkDirty();
  if (predictor_ && predictor_->SupportsGuidance()) {
    if (ImGui::Checkbox("Default guidance", &session_.auto_guidance)) MarkDirty();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Classifier-free guidance: higher follows the action more closely, lower varies more (1 = none).");
    if (!session_.auto_guidance && ImGui::SliderFloat("Guidance", &session_.guidance, kGuidanceRange.lo, kGuidanceRange.hi, "%.1f")) MarkDirty();
  }
  if (ImGui::Checkbox("Random heading change", &session_.random_turn)) MarkDirty();
  if (!session_.random_turn && ImGui::SliderFloat("Turn", &session_.turn_deg, kTurnRange.lo, kTurnRange.hi, "%.0f deg")) MarkDirty();
  if (ImGui::Checkbox("Auto distance", &session_.auto_distance)) MarkDirty();
  if (!session_.auto_distance && ImGui::SliderFloat("Distance", &session_.distance_m, kDistanceRange.lo, kDistanceRange.hi, "%.2f m")) MarkDirty();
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
        session_.turn_deg = std::clamp(2.0f * motion::WrapAngle(dir - yaw) * kRadToDeg, kTurnRange.lo, kTurnRange.hi);
        session_.random_turn = false;
        session_.auto_distance = false;
        session_.distance_m = std::min(glm::length(d), kDistanceRange.hi);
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

}  // namespace ainb::studio::detail
