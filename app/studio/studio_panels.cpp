// Studio: the ImGui panels, timeline, prompts and messages: views over the
// document and the jobs (see studio.h).
#include "app/studio/studio.h"

namespace ainb::studio::detail {

void Studio::DrawMenu() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("Open clip...", "Ctrl+O")) Ask(PathPrompt::Purpose::kOpenClip, "");
    if (ImGui::BeginMenu("Open recent", !recent_.empty())) {
      for (const std::string& r : recent_)
        if (ImGui::MenuItem(r.c_str())) {
          Try([&] { jobs_->Load(doc_, r); });
        }
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Built-in walk")) jobs_->Load(doc_, "builtin");
    ImGui::Separator();
    if (ImGui::MenuItem("Open session...")) Ask(PathPrompt::Purpose::kOpenSession, "session.json");
    if (ImGui::MenuItem("Save session", "Ctrl+S")) {
      if (doc_.SessionPath().empty()) Ask(PathPrompt::Purpose::kSaveSession, "session.json");
      else Try([&] { doc_.SaveSessionTo(doc_.SessionPath()); });
    }
    if (ImGui::MenuItem("Save session as...")) Ask(PathPrompt::Purpose::kSaveSession, "session.json");
    ImGui::Separator();
    if (ImGui::MenuItem("Export glTF (.glb)...", "Ctrl+E")) Ask(PathPrompt::Purpose::kExportGlb, "prediction.glb");
    if (ImGui::MenuItem("Export BVH...")) Ask(PathPrompt::Purpose::kExportBvh, "prediction.bvh");
    if (ImGui::MenuItem("Screenshot...")) Ask(PathPrompt::Purpose::kScreenshot, "screenshot.png");
    if (ImGui::MenuItem("Filmstrip PNG...")) Ask(PathPrompt::Purpose::kFilmstrip, "filmstrip.png");
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) quit_prompt_ = doc_.Dirty() && !offscreen_, quit_ = !quit_prompt_;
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
  ImGui::TextDisabled("   %s", jobs_->Status().c_str());
  MarkWindowOpaque();
  ImGui::EndMainMenuBar();
}

void Studio::Ask(PathPrompt::Purpose purpose, const char* default_path) {
  prompt_.purpose = purpose;
  std::snprintf(prompt_.path, sizeof prompt_.path, "%s", default_path);
  prompt_.open_requested = true;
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
  StudioSession& session = doc_.EditSession();
  ImGui::TextWrapped("History: %s", doc_.SourceName().c_str());
  const auto [h_first, h_count] = doc_.HistoryRange();
  ImGui::Text("%d frames; now = frame %d, history %d..%d", doc_.Source().FrameCount(), h_first + h_count - 1, h_first, h_first + h_count - 1);
  if (ImGui::Button("Now = playhead") && doc_.Display().empty()) doc_.SetNow(doc_.GetPlayback().Frame());
  ImGui::SameLine();
  if (ImGui::Button("Now = end")) doc_.SetNow(-1);
  if (ImGui::SliderInt("History", &session.history_frames, kHistoryFramesRange.lo, kHistoryFramesRange.hi, "%d frames",
                       ImGuiSliderFlags_Logarithmic)) doc_.MarkDirty();
  ImGui::Separator();
  // Future action.
  const char* current = session.action.empty() ? (jobs_->Actions().empty() ? "(no model)" : jobs_->Actions()[0].c_str()) : session.action.c_str();
  if (ImGui::BeginCombo("Action", current)) {
    for (const std::string& a : jobs_->Actions())
      if (ImGui::Selectable(a.c_str(), a == session.action)) {
        session.action = a;
        doc_.MarkDirty();
      }
    ImGui::EndCombo();
  }
  ImGui::TextUnformatted("Transition");
  for (const std::string& g : motion::GaitNames()) {
    ImGui::SameLine();
    if (ImGui::RadioButton(g.c_str(), session.gait == g)) {
      session.gait = g;
      doc_.MarkDirty();
    }
  }
  if (ImGui::SliderInt("Samples", &session.samples, kSamplesRange.lo, kSamplesRange.hi)) doc_.MarkDirty();
  int seed = static_cast<int>(session.seed);
  if (ImGui::InputInt("Seed", &seed)) {
    session.seed = static_cast<uint64_t>(std::max(seed, 0));
    doc_.MarkDirty();
  }
  if (ImGui::SliderInt("Steps", &session.diffusion_steps, kStepsRange.lo, kStepsRange.hi, "%d DDIM", ImGuiSliderFlags_Logarithmic)) doc_.MarkDirty();
  if (ImGui::SliderFloat("Noise", &session.ddim_eta, kEtaRange.lo, kEtaRange.hi, "eta %.2f")) doc_.MarkDirty();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Fresh noise at each denoising step: 1 = ancestral (the default: targets skate less), 0 = deterministic DDIM.");
  if (jobs_->HasModels() && jobs_->Model()->SupportsGuidance()) {
    if (ImGui::Checkbox("Default guidance", &session.auto_guidance)) doc_.MarkDirty();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Classifier-free guidance: higher follows the action more closely, lower varies more (1 = none).");
    if (!session.auto_guidance && ImGui::SliderFloat("Guidance", &session.guidance, kGuidanceRange.lo, kGuidanceRange.hi, "%.1f")) doc_.MarkDirty();
  }
  // The last stage's placement (a chain's last stage, else the prediction's).
  StagePlacement& placement = session.LastPlacement();
  if (ImGui::Checkbox("Random heading change", &placement.random_turn)) doc_.MarkDirty();
  // With a prediction, moving the target regenerates only its transitions, live.
  bool placed = false;
  if (!placement.random_turn && ImGui::SliderFloat("Turn", &placement.turn_deg, kTurnRange.lo, kTurnRange.hi, "%.0f deg")) placed = true;
  if (ImGui::Checkbox("Auto distance", &placement.auto_distance)) placed = true;
  if (!placement.auto_distance && ImGui::SliderFloat("Distance", &placement.distance_m, kDistanceRange.lo, kDistanceRange.hi, "%.2f m"))
    placed = true;
  if (placed) {
    doc_.MarkDirty();
    PlacementChanged();
  }
  ImGui::TextDisabled(!doc_.CanPlaceTarget()         ? "Ctrl+drag on the ground places the target."
                      : session.chain.empty() ? "Ctrl+drag on the ground moves the targets."
                                              : "Ctrl+drag moves the last stage's targets.");
  if (jobs_->HasModels() && jobs_->Model()->HasSampler() && ImGui::Checkbox("Diversity sampler", &session.use_sampler)) doc_.MarkDirty();
  ImGui::Separator();
  const JobState st = jobs_->State();
  ImGui::BeginDisabled(!jobs_->HasModels());
  if (ImGui::Button(jobs_->Busy() ? "Restart (P)" : "Predict (P)", ImVec2(140, 0))) Try([&] { jobs_->StartPredict(doc_); });
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!jobs_->Busy());
  if (ImGui::Button("Cancel (Esc)", ImVec2(140, 0))) jobs_->Cancel();
  ImGui::EndDisabled();
  if (jobs_->Busy()) {
    const JobProgress p = jobs_->Progress();
    const float frac = p.steps > 0 ? static_cast<float>(p.step) / p.steps : 0.0f;
    const float overall = p.stage == "target" ? 0.9f * frac : p.stage == "transition" ? 0.9f + 0.1f * frac : 0.0f;
    char label[96];
    std::snprintf(label, sizeof label, "%s %s %d/%d", JobStateName(st), p.stage.c_str(), p.step, p.steps);
    ImGui::ProgressBar(overall, ImVec2(-1, 0), label);
  } else {
    ImGui::TextDisabled("last job %.0f ms", jobs_->LastJobMs());
  }
  if (doc_.HasPrediction()) {
    ImGui::Separator();
    ImGui::TextUnformatted("Keep the targets:");
    const char* gnames[] = {"same gait", "Walk", "Jog", "Run", "Step"};
    ImGui::SetNextItemWidth(110);
    int gi = retransition_gait_ + 1;
    if (ImGui::Combo("##regait", &gi, gnames, 5)) retransition_gait_ = gi - 1;
    ImGui::SameLine();
    if (ImGui::Button("New transition (T)"))
      Try([&] { jobs_->StartRetransition(doc_, retransition_gait_ < 0 ? "" : motion::GaitNames()[retransition_gait_]); });
    ImGui::TextUnformatted("Then:");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    if (ImGui::BeginCombo("##chainact", chain_action_[0] ? chain_action_ : "action")) {
      for (const std::string& a : jobs_->Actions())
        if (ImGui::Selectable(a.c_str())) std::snprintf(chain_action_, sizeof chain_action_, "%s", a.c_str());
      ImGui::EndCombo();
    }
    ImGui::SameLine();
    ImGui::SetNextItemWidth(70);
    const char* gn[] = {"Walk", "Jog", "Run", "Step"};
    ImGui::Combo("##chaingait", &chain_gait_, gn, 4);
    ImGui::SameLine();
    ImGui::BeginDisabled(chain_action_[0] == 0);
    if (ImGui::Button("Chain")) Try([&] { jobs_->StartChain(doc_, chain_action_, gn[chain_gait_]); });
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
  const StudioSession& session = doc_.Session();
  const motion::Clip& c = doc_.Displayed();
  const auto& stats = doc_.DisplayedPrepared().contacts.stats;
  ImGui::Text("%d frames, %.2f s; turn %.0f deg, %.2f m/s", c.FrameCount(), c.DurationS(),
              motion::TotalHeadingChangeRad(c) * kRadToDeg, motion::MeanRootSpeedMS(c));
  ImGui::Text("whole clip: slide %.1f cm/s, skating %.0f%%", stats.mean_sliding_cm_s, 100.0f * stats.skating_ratio);
  if (doc_.HasPrediction()) {
    ImGui::Separator();
    ImGui::Text("%s after a %s transition: %zu samples", doc_.Prediction().future_action.c_str(),
                motion::GaitNames()[static_cast<int>(doc_.Prediction().transition_gait)].c_str(), doc_.Prediction().samples.size());
    ImGui::Text("MDM %.0f ms, AinB-VAE %.0f ms, total %.0f ms", doc_.Prediction().mdm_ms, doc_.Prediction().vae_ms, doc_.Prediction().total_ms);
    // Sample strip: one button per sample, its transition sliding below.
    for (int i = 0; i < static_cast<int>(doc_.Prediction().samples.size()); ++i) {
      if (i % 8) ImGui::SameLine();
      char b[16];
      std::snprintf(b, sizeof b, "%d", i + 1);
      const bool chosen = i == session.chosen_sample;
      if (chosen) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
      if (ImGui::Button(b, ImVec2(30, 0))) doc_.Select(i);
      if (chosen) ImGui::PopStyleColor();
      if (ImGui::IsItemHovered())
        ImGui::SetTooltip("turn %.0f deg, transition slide %.1f cm/s", doc_.Prediction().samples[i].transition_heading_change_deg,
                          doc_.Prediction().samples[i].transition_sliding.mean_sliding_cm_s);
    }
    bool show_all = session.show_all_samples;
    if (ImGui::Checkbox("Show all samples", &show_all)) doc_.SetShowAll(show_all);
    if (ImGui::BeginTable("samples", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("#");
      ImGui::TableSetupColumn("turn");
      ImGui::TableSetupColumn("dpsi");
      ImGui::TableSetupColumn("slide cm/s");
      ImGui::TableSetupColumn("skate");
      ImGui::TableHeadersRow();
      for (int i = 0; i < static_cast<int>(doc_.Prediction().samples.size()); ++i) {
        const ml::PredictedSample& s = doc_.Prediction().samples[i];
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::Text(i == session.chosen_sample ? "%d *" : "%d", i + 1);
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
    int m = session.compare == "interp" ? 1 : session.compare == "inertialization" ? 2 : 0;
    if (ImGui::Combo("Compare", &m, methods, 3)) doc_.SetCompare(methods[m]);
    bool lock = session.foot_lock;
    if (ImGui::Checkbox("Foot lock", &lock)) doc_.SetFootLock(lock);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Hold planted feet where they landed, the compare ghost's too (leg IK after the history; the root stays as generated)");
    // The transitions side by side: as drawn and, with the lock on, raw.
    if (ImGui::BeginTable("transitions", 3, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
      ImGui::TableSetupColumn("transition");
      ImGui::TableSetupColumn("slide cm/s");
      ImGui::TableSetupColumn("skate");
      ImGui::TableHeadersRow();
      for (const TransitionSlidingRow& r : doc_.TransitionSlidingRows()) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(r.label.c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%.1f", r.sliding.mean_sliding_cm_s);
        ImGui::TableNextColumn();
        ImGui::Text("%.0f%%", 100.0f * r.sliding.skating_ratio);
      }
      ImGui::EndTable();
    }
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
  const char* play = doc_.GetPlayback().State() == PlaybackState::kPlaying ? "Pause" : "Play";
  if (ImGui::Button(play, ImVec2(60, 0))) doc_.GetPlayback().TogglePlayPause();
  ImGui::SameLine();
  if (ImGui::Button("Stop")) doc_.GetPlayback().Stop();
  ImGui::SameLine();
  if (ImGui::Button("<")) doc_.GetPlayback().Step(-1);
  ImGui::SameLine();
  if (ImGui::Button(">")) doc_.GetPlayback().Step(1);
  ImGui::SameLine();
  bool loop = doc_.GetPlayback().Loop();
  if (ImGui::Checkbox("Loop", &loop)) doc_.GetPlayback().SetLoop(loop);
  ImGui::SameLine();
  float speed = doc_.GetPlayback().Speed();
  ImGui::SetNextItemWidth(120);
  if (ImGui::SliderFloat("Speed", &speed, 0.1f, 4.0f, "%.2fx")) doc_.GetPlayback().SetSpeed(speed);
  ImGui::SameLine();
  const motion::Clip& c = doc_.Displayed();
  ImGui::Text("frame %d / %d   %.2f s", doc_.GetPlayback().Frame(), c.FrameCount() - 1, doc_.GetPlayback().Frame() / c.Fps());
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
    doc_.GetPlayback().Seek(std::clamp(f, 0, n - 1));
  }
  const float y0 = p0.y + 4, y1 = y0 + bar_h;
  dl->AddRectFilled(ImVec2(p0.x, y0), ImVec2(p0.x + w, y1), ToImColor(renderer::SegmentColor(renderer::SegmentKind::kPlain)));
  const renderer::PreparedClip& pc = doc_.DisplayedPrepared();
  std::vector<renderer::ClipSegment> segs = pc.segments;
  if (doc_.Display().empty()) {
    const auto [first, count] = doc_.HistoryRange();
    segs = {{renderer::SegmentKind::kHistory, first, count}};
  }
  for (const auto& s : segs)
    dl->AddRectFilled(ImVec2(x_of(s.first), y0), ImVec2(x_of(s.first + s.count - 1) + 1, y1), ToImColor(renderer::SegmentColor(s.kind)));
  // History bracket: the frames the model reads before "now".
  {
    const int first = doc_.Display().empty() ? doc_.HistoryRange().first : doc_.PrefixFrames();
    const int count = doc_.Display().empty() ? doc_.HistoryRange().second : doc_.Prediction().samples[0].history_frames;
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
  const float xp = x_of(static_cast<float>(doc_.GetPlayback().Frame()));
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
      Try([&] {
        switch (prompt_.purpose) {
          case PathPrompt::Purpose::kOpenClip: jobs_->Load(doc_, p); break;
          case PathPrompt::Purpose::kOpenSession: jobs_->Open(doc_, p); break;
          case PathPrompt::Purpose::kSaveSession: doc_.SaveSessionTo(p); break;
          case PathPrompt::Purpose::kExportGlb: doc_.ExportGlb(p, prompt_.per_segment, bodies_); break;
          case PathPrompt::Purpose::kExportBvh: doc_.ExportBvh(p); break;
          case PathPrompt::Purpose::kScreenshot: pending_screenshot_ = p; break;
          case PathPrompt::Purpose::kFilmstrip: pending_filmstrip_ = p; break;
          case PathPrompt::Purpose::kNone: break;
        }
      });
      recent_ = LoadRecentFiles();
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
        doc_.SaveSessionTo(doc_.SessionPath().empty() ? "session.json" : doc_.SessionPath());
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
      Try([&] {
        jobs_->Open(doc_, AutosavePath());
        doc_.ClearSessionPath();
        doc_.MarkDirty();
      });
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

}  // namespace ainb::studio::detail
