// Studio: keyboard shortcuts, the 3D viewport (camera, Ctrl+drag target
// placement) and the scene it draws (see studio.h).
#include "app/studio/studio.h"

namespace ainb::studio::detail {

void Studio::HandleShortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  auto pressed = [](int glfw_key) { return ImGui::IsKeyPressed(glfw_key, false); };
  if (io.KeyCtrl) {
    if (pressed(GLFW_KEY_O)) Ask(PathPrompt::Purpose::kOpenClip, "");
    if (pressed(GLFW_KEY_E)) Ask(PathPrompt::Purpose::kExportGlb, "prediction.glb");
    if (pressed(GLFW_KEY_S)) {
      if (doc_.SessionPath().empty()) Ask(PathPrompt::Purpose::kSaveSession, "session.json");
      else Try([&] { doc_.SaveSessionTo(doc_.SessionPath()); });
    }
    return;
  }
  Playback& playback = doc_.GetPlayback();
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) playback.TogglePlayPause();
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) playback.Step(io.KeyShift ? -10 : -1);
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) playback.Step(io.KeyShift ? 10 : 1);
  if (pressed(GLFW_KEY_HOME)) playback.Seek(0);
  if (pressed(GLFW_KEY_END)) playback.Seek(playback.FrameCount() - 1);
  if (pressed(GLFW_KEY_F1)) show_help_ = !show_help_;
  if (pressed(GLFW_KEY_ESCAPE)) jobs_->Cancel();
  if (pressed(GLFW_KEY_P)) Try([&] { jobs_->StartPredict(doc_); });
  if (pressed(GLFW_KEY_T) && doc_.HasPrediction()) Try([&] { jobs_->StartRetransition(doc_, doc_.Session().transition_gait); });
  if (pressed(GLFW_KEY_N) && doc_.Display().empty()) doc_.SetNow(playback.Frame());
  for (int k = 0; k < 9; ++k)
    if (pressed(GLFW_KEY_1 + k) && doc_.HasPrediction() && k < static_cast<int>(doc_.Prediction().samples.size())) doc_.Select(k);
}

void Studio::HandleViewport() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  if (io.KeyCtrl && ImGui::IsMouseDown(ImGuiMouseButton_Left) && (doc_.Display().empty() || doc_.CanPlaceTarget())) {
    // The ground point under the mouse becomes the target's start; with a
    // prediction, its transitions follow the drag (targets kept).
    const int w = surface_->Width(), h = surface_->Height();
    const glm::mat4 inv = glm::inverse(camera_.ViewProjection(static_cast<float>(w) / h));
    const float x = 2.0f * io.MousePos.x / w - 1.0f, y = 1.0f - 2.0f * io.MousePos.y / h;
    glm::vec4 a = inv * glm::vec4(x, y, -1.0f, 1.0f), b = inv * glm::vec4(x, y, 1.0f, 1.0f);
    const glm::vec3 pa = glm::vec3(a) / a.w, pb = glm::vec3(b) / b.w;
    if (std::fabs(pb.y - pa.y) > 1e-6f) {
      const float t = -pa.y / (pb.y - pa.y);
      if (t > 0.0f && doc_.PlaceTargetAt(pa + t * (pb - pa))) PlacementChanged();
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
  if (!jobs_->HasModels()) return;  // the default distance is the transition model's
  const glm::vec3 p = doc_.PlacementOrigin();
  const motion::PlacedStart at = doc_.PlacementPreview(jobs_->TransitionFrames());
  const glm::vec3 start(p.x, 0.02f, p.z);
  const glm::vec3 end(at.position.x, 0.02f, at.position.z);
  const glm::vec4 col(0.9f, 0.35f, 0.05f, 1.0f);
  scene.lines.push_back({start, col});
  scene.lines.push_back({end, col});
  // The target's heading at its start: an arrow head.
  const glm::vec3 f(std::sin(at.heading_rad), 0.0f, std::cos(at.heading_rad)), r(f.z, 0.0f, -f.x);
  const glm::vec3 tip = end + 0.35f * f;
  scene.overlay_triangles.push_back({tip, col});
  scene.overlay_triangles.push_back({end + 0.12f * r, col});
  scene.overlay_triangles.push_back({end - 0.12f * r, col});
  scene.lines.push_back({end, col});
  scene.lines.push_back({tip, col});
}

void Studio::BuildScene(renderer::Scene& scene) {
  const int frame = doc_.GetPlayback().Frame();
  std::vector<const renderer::PreparedClip*> drawn;
  if (doc_.Display().empty()) {
    // Before predicting: the source with its history window tinted.
    const auto [first, count] = doc_.HistoryRange();
    renderer::PreparedClip& source = doc_.SourcePrepared();
    source.segments = {{renderer::SegmentKind::kHistory, first, count}};
    renderer::AddFrame(scene, source, frame, overlays_, bodies_);
    drawn.push_back(&source);
    if (show_placement_) AddPlacementArrow(scene);
  } else {
    const int chosen = doc_.Chosen();
    const std::vector<DisplaySample>& display = doc_.Display();
    renderer::AddFrame(scene, *display[chosen].prepared, frame, overlays_, bodies_);
    drawn.push_back(display[chosen].prepared.get());
    if (doc_.Session().show_all_samples) {
      renderer::OverlayOptions plain;
      const size_t captions = scene.captions.size();
      for (int i = 0; i < static_cast<int>(display.size()); ++i)
        if (i != chosen) renderer::AddFrame(scene, *display[i].ghost, frame, plain, bodies_);
      scene.captions.resize(captions);  // the chosen sample's caption only
    }
    if (doc_.Compare().prepared) {
      renderer::OverlayOptions ov = overlays_;
      ov.ghost_count = 0;
      const size_t captions = scene.captions.size();
      renderer::AddFrame(scene, *doc_.Compare().prepared, frame, ov, bodies_);
      for (size_t i = captions; i < scene.captions.size(); ++i) scene.captions[i] = doc_.Compare().method + " (ghost): " + scene.captions[i];
    }
    if (show_placement_ && doc_.CanPlaceTarget() && jobs_->Busy()) AddPlacementArrow(scene);  // while a move is computed
  }
  renderer::FinishScene(scene, drawn, overlays_);
  if (follow_) {
    const renderer::PreparedClip& pc = doc_.DisplayedPrepared();
    const int f = std::clamp(frame, 0, pc.clip->FrameCount() - 1);
    const glm::vec3 root = pc.positions_m[static_cast<size_t>(f) * pc.clip->JointCount()];
    camera_.Follow(glm::vec3(root.x, 0.85f, root.z));
  }
}

}  // namespace ainb::studio::detail
