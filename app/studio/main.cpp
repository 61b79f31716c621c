// ainb-studio: the desktop studio. This build is the viewer half of the
// studio: load a history clip (the built-in walk by default; BVH, AMASS npz
// or the tool's .glb by argument or drag-and-drop), play it on a timeline
// with the renderer's body, overlays and camera, export .glb/BVH and
// screenshots. Prediction arrives with the models (issue #3).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "renderer/gl.h"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "app/studio/playback.h"
#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/gltf_export.h"
#include "motion/import.h"
#include "motion/kinematics.h"
#include "renderer/clip_view.h"
#include "renderer/gl_renderer.h"
#include "renderer/surface.h"

namespace {

using namespace ainb;

struct StudioArgs {
  std::string clip;
  bool headless = false;
  std::string screenshot, glb, bvh;
  int exit_after = 0;
  int seek = -1;
  int width = 1280, height = 720;
};

// Everything the UI shows about the loaded clip.
struct Document {
  std::string name = "built-in walk";
  std::unique_ptr<motion::Clip> clip;
  std::unique_ptr<renderer::PreparedClip> prepared;

  void Load(motion::Clip c, std::string n) {
    auto next = std::make_unique<motion::Clip>(std::move(c));
    auto prep = std::make_unique<renderer::PreparedClip>(renderer::PreparedClip::Make(*next));
    clip = std::move(next);  // only replace once everything succeeded
    prepared = std::move(prep);
    name = std::move(n);
  }
};

std::string g_dropped_path;  // set by the GLFW drop callback, read by the UI loop

void OnDrop(GLFWwindow*, int count, const char** paths) {
  if (count > 0) g_dropped_path = paths[0];
}

int RunStudio(const StudioArgs& a) {
  Document doc;
  if (a.clip.empty() || a.clip == "builtin") {
    doc.Load(motion::MakeBuiltinWalk(), "built-in walk");
  } else {
    motion::ImportOptions o;
    o.target_fps = 30.0f;
    doc.Load(motion::ImportClip(a.clip, o).clip, a.clip);
  }
  const bool offscreen = a.headless || !renderer::DisplayAvailable();
  std::unique_ptr<renderer::Surface> surface =
      offscreen ? renderer::CreateOffscreenSurface(a.width, a.height)
                : renderer::CreateWindowSurface(a.width, a.height, "AinB Studio");
  if (!offscreen) glfwSetDropCallback(surface->Window(), OnDrop);
  renderer::GlRenderer gl;
  renderer::BodyLibrary bodies;

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  ImGui::StyleColorsLight();
  if (!offscreen) ImGui_ImplGlfw_InitForOpenGL(surface->Window(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  studio::Playback playback(doc.clip->FrameCount(), doc.clip->Fps());
  playback.Play();
  if (a.seek >= 0) {
    playback.Seek(a.seek);
    playback.Pause();
  }
  renderer::OverlayOptions overlays;
  overlays.contacts = overlays.slide = true;
  renderer::Camera camera;
  bool follow = true;
  std::string error;
  const int frames_to_run = a.exit_after > 0 ? a.exit_after : (offscreen ? 2 : -1);
  double last_time = offscreen ? 0.0 : glfwGetTime();

  for (int tick = 0; frames_to_run < 0 || tick < frames_to_run; ++tick) {
    if (surface->PollShouldClose()) break;
    const double now = offscreen ? tick / 60.0 : glfwGetTime();
    playback.Advance(now - last_time);
    last_time = now;
    if (!g_dropped_path.empty()) {
      try {
        motion::ImportOptions o;
        o.target_fps = 30.0f;
        doc.Load(motion::ImportClip(g_dropped_path, o).clip, g_dropped_path);
        playback.Reset(doc.clip->FrameCount(), doc.clip->Fps());
        playback.Play();
      } catch (const std::exception& e) {
        error = e.what();  // the previous clip stays loaded
      }
      g_dropped_path.clear();
    }
    if (offscreen) {
      io.DisplaySize = ImVec2(static_cast<float>(surface->Width()), static_cast<float>(surface->Height()));
      io.DeltaTime = 1.0f / 60.0f;
    } else {
      ImGui_ImplGlfw_NewFrame();
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();

    // Viewport interaction where ImGui does not want the mouse.
    if (!io.WantCaptureMouse) {
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left)) camera.Orbit(-io.MouseDelta.x * 0.008f, io.MouseDelta.y * 0.008f);
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Right) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) {
        follow = false;
        camera.Pan(-io.MouseDelta.x * 0.0015f, io.MouseDelta.y * 0.0015f);
      }
      if (io.MouseWheel != 0.0f) camera.Zoom(std::pow(1.1f, io.MouseWheel));
    }
    if (!io.WantCaptureKeyboard) {
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Space))) playback.TogglePlayPause();
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_LeftArrow))) playback.Step(-1);
      if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_RightArrow))) playback.Step(1);
    }

    const int frame = playback.Frame();
    renderer::Scene scene;
    renderer::AddFrame(scene, *doc.prepared, frame, overlays, bodies);
    renderer::FinishScene(scene, {doc.prepared.get()}, overlays);
    if (follow) {
      const glm::vec3 root = doc.prepared->positions_m[static_cast<size_t>(frame) * doc.clip->JointCount()];
      camera.Follow(glm::vec3(root.x, 0.85f, root.z));
    }

    ImGui::SetNextWindowPos(ImVec2(10, 90), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(330, 0), ImGuiCond_FirstUseEver);
    ImGui::Begin("AinB Studio");
    ImGui::TextWrapped("History: %s", doc.name.c_str());
    ImGui::Text("%d frames, %.0f fps, %.2f s", doc.clip->FrameCount(), doc.clip->Fps(), doc.clip->DurationS());
    const auto& st = doc.prepared->contacts.stats;
    ImGui::Text("turn %.1f deg, root %.2f m/s", motion::TotalHeadingChangeRad(*doc.clip) * 57.2958f,
                motion::MeanRootSpeedMS(*doc.clip));
    ImGui::Text("contact L %d / R %d, slide %.2f cm/s", st.contact_frames_left, st.contact_frames_right, st.mean_sliding_cm_s);
    ImGui::Separator();
    const char* state = playback.State() == studio::PlaybackState::kPlaying  ? "Pause"
                        : playback.State() == studio::PlaybackState::kPaused ? "Play"
                                                                              : "Play";
    if (ImGui::Button(state)) playback.TogglePlayPause();
    ImGui::SameLine();
    if (ImGui::Button("Stop")) playback.Stop();
    ImGui::SameLine();
    if (ImGui::Button("<")) playback.Step(-1);
    ImGui::SameLine();
    if (ImGui::Button(">")) playback.Step(1);
    ImGui::SameLine();
    bool loop = playback.Loop();
    if (ImGui::Checkbox("Loop", &loop)) playback.SetLoop(loop);
    int f = frame;
    if (ImGui::SliderInt("Frame", &f, 0, doc.clip->FrameCount() - 1)) playback.Seek(f);
    float speed = playback.Speed();
    if (ImGui::SliderFloat("Speed", &speed, 0.1f, 4.0f, "%.2fx")) playback.SetSpeed(speed);
    ImGui::Separator();
    ImGui::Checkbox("Contacts", &overlays.contacts);
    ImGui::SameLine();
    ImGui::Checkbox("Slide", &overlays.slide);
    ImGui::SameLine();
    ImGui::Checkbox("Path", &overlays.trajectory);
    ImGui::Checkbox("Skeleton", &overlays.skeleton);
    ImGui::SameLine();
    ImGui::Checkbox("Follow", &follow);
    ImGui::SliderInt("Ghosts", &overlays.ghost_count, 0, 8);
    ImGui::Separator();
    ImGui::TextDisabled("Prediction (MDM + AinB-VAE) ships with the models.");
    ImGui::TextDisabled("Drop a BVH / npz / glb here to load it.");
    ImGui::End();
    if (!error.empty()) {
      ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, 40), ImGuiCond_Always, ImVec2(0.5f, 0.0f));
      ImGui::Begin("Error", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
      ImGui::TextUnformatted(error.c_str());
      if (ImGui::Button("Dismiss")) error.clear();
      ImGui::End();
    }
    renderer::DrawAnnotations(scene, surface->Width(), surface->Height());
    ImGui::Render();
    gl.Render(scene, camera, surface->Width(), surface->Height());
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    const bool last = frames_to_run > 0 && tick == frames_to_run - 1;
    if (last && !a.screenshot.empty()) {
      glFinish();
      renderer::WritePng(a.screenshot, surface->Width(), surface->Height(), surface->ReadPixelsRgba());
      std::printf("wrote %s (%s)\n", a.screenshot.c_str(), surface->GlDescription().c_str());
    }
    surface->Present();
  }
  ImGui_ImplOpenGL3_Shutdown();
  if (!offscreen) ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  if (!a.glb.empty()) {
    motion::WriteGlbFile(a.glb, {motion::GltfAnimation{"history", doc.clip.get(), {{"history", 0, doc.clip->FrameCount()}}}});
    std::printf("wrote %s\n", a.glb.c_str());
  }
  if (!a.bvh.empty()) {
    motion::WriteBvhFile(*doc.clip, a.bvh);
    std::printf("wrote %s\n", a.bvh.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"AinB Studio: action-driven human motion prediction (viewer build: load, play, inspect, export)"};
  StudioArgs a;
  app.add_option("CLIP", a.clip, "History clip (BVH / AMASS .npz / .glb); default: the built-in walk");
  app.add_flag("--headless", a.headless, "Render offscreen (OSMesa) even when a display exists");
  app.add_option("--screenshot", a.screenshot, "Write a PNG of the last frame");
  app.add_option("--glb", a.glb, "Export the loaded clip as glTF binary on exit");
  app.add_option("--bvh", a.bvh, "Export the loaded clip as BVH on exit");
  app.add_option("--seek", a.seek, "Start paused at this frame");
  app.add_option("--exit-after", a.exit_after, "Quit after N frames (0 = run until closed; offscreen default 2)");
  app.add_option("--width", a.width, "Window/offscreen width")->check(CLI::Range(64, 8192));
  app.add_option("--height", a.height, "Window/offscreen height")->check(CLI::Range(64, 8192));
  CLI11_PARSE(app, argc, argv);
  try {
    return RunStudio(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ainb-studio: error: %s\n", e.what());
    return 1;
  }
}
