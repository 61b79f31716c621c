// ainb-studio: the desktop studio. Until the studio issue lands this is a
// working shell: it opens a window (or renders offscreen without a display),
// loads a history clip (the built-in walk by default), plays it as a stick
// figure with a frame slider and the clip's figures, and can export the
// clip as .glb and a screenshot as PNG.
#include <cmath>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "renderer/gl.h"

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/gltf_export.h"
#include "motion/import.h"
#include "motion/kinematics.h"
#include "renderer/surface.h"

namespace {

struct StudioArgs {
  std::string clip;
  bool headless = false;
  std::string screenshot;
  std::string glb;
  int exit_after = 0;
  int width = 1280, height = 720;
};

// Draws the pose of one frame as a stick figure in a 3/4 view.
void DrawStickFigure(ImDrawList* dl, ImVec2 origin, float scale, const std::vector<glm::vec3>& pos, int frame,
                     const ainb::motion::Skeleton& skel, const std::vector<uint8_t>& contact) {
  const int n = skel.JointCount();
  const glm::vec3 root = pos[static_cast<size_t>(frame) * n];
  auto project = [&](const glm::vec3& p) {
    const glm::vec3 q = p - glm::vec3(root.x, 0.0f, root.z);
    const float a = 0.6f;
    return ImVec2(origin.x + (q.x * std::cos(a) - q.z * std::sin(a)) * scale,
                  origin.y - (q.y + 0.25f * (q.x * std::sin(a) + q.z * std::cos(a))) * scale);
  };
  // Ground grid around the body.
  for (int i = -4; i <= 4; ++i) {
    const float g = i * 0.5f;
    dl->AddLine(project(glm::vec3(root.x + g, 0, root.z - 2)), project(glm::vec3(root.x + g, 0, root.z + 2)),
                IM_COL32(70, 75, 85, 255));
    dl->AddLine(project(glm::vec3(root.x - 2, 0, root.z + g)), project(glm::vec3(root.x + 2, 0, root.z + g)),
                IM_COL32(70, 75, 85, 255));
  }
  for (int j = 1; j < n; ++j) {
    const glm::vec3& a = pos[static_cast<size_t>(frame) * n + skel.parents[j]];
    const glm::vec3& b = pos[static_cast<size_t>(frame) * n + j];
    dl->AddLine(project(a), project(b), IM_COL32(230, 200, 140, 255), 4.0f);
  }
  for (int s = 0; s < ainb::motion::kFootSlotCount; ++s) {
    const bool on = contact[static_cast<size_t>(frame) * ainb::motion::kFootSlotCount + s] != 0;
    const glm::vec3& p = pos[static_cast<size_t>(frame) * n + ainb::motion::FootSlotJoint(s)];
    dl->AddCircleFilled(project(p), 6.0f, on ? IM_COL32(80, 220, 120, 255) : IM_COL32(120, 120, 120, 255));
  }
}

int RunStudio(const StudioArgs& a) {
  using namespace ainb;
  motion::Clip clip = motion::MakeBuiltinWalk();
  std::string clip_name = "built-in walk";
  if (!a.clip.empty() && a.clip != "builtin") {
    motion::ImportOptions o;
    o.target_fps = 30.0f;
    clip = motion::ImportClip(a.clip, o).clip;
    clip_name = a.clip;
  }
  const std::vector<glm::vec3> positions = motion::GlobalPositions(clip);
  const motion::ContactAnalysis contacts = motion::AnalyzeContacts(clip);

  const bool offscreen = a.headless || !renderer::DisplayAvailable();
  std::unique_ptr<renderer::Surface> surface =
      offscreen ? renderer::CreateOffscreenSurface(a.width, a.height)
                : renderer::CreateWindowSurface(a.width, a.height, "AinB Studio");
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  ImGui::StyleColorsDark();
  if (!offscreen) ImGui_ImplGlfw_InitForOpenGL(surface->Window(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int frame = 0;
  bool playing = true;
  const int frames_to_run = a.exit_after > 0 ? a.exit_after : (offscreen ? 2 : -1);
  for (int tick = 0; frames_to_run < 0 || tick < frames_to_run; ++tick) {
    if (surface->PollShouldClose()) break;
    if (offscreen) {
      io.DisplaySize = ImVec2(static_cast<float>(surface->Width()), static_cast<float>(surface->Height()));
      io.DeltaTime = 1.0f / 60.0f;
    } else {
      ImGui_ImplGlfw_NewFrame();
    }
    ImGui_ImplOpenGL3_NewFrame();
    ImGui::NewFrame();

    ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, 300), ImGuiCond_FirstUseEver);
    ImGui::Begin("AinB Studio");
    ImGui::Text("History clip: %s", clip_name.c_str());
    ImGui::Text("%d frames at %.0f fps (%.2f s)", clip.FrameCount(), clip.Fps(), clip.DurationS());
    ImGui::Text("Heading change %.1f deg, root speed %.2f m/s", motion::TotalHeadingChangeRad(clip) * 57.2958f,
                motion::MeanRootSpeedMS(clip));
    ImGui::Text("Contacts L %d / R %d frames, sliding %.2f cm/s", contacts.stats.contact_frames_left,
                contacts.stats.contact_frames_right, contacts.stats.mean_sliding_cm_s);
    ImGui::Separator();
    ImGui::Checkbox("Play", &playing);
    ImGui::SliderInt("Frame", &frame, 0, clip.FrameCount() - 1);
    ImGui::Separator();
    ImGui::TextWrapped("Prediction (MDM + AinB-VAE) is not in this build yet: the models ship with issue #3.");
    ImGui::End();

    DrawStickFigure(ImGui::GetBackgroundDrawList(), ImVec2(io.DisplaySize.x * 0.6f, io.DisplaySize.y * 0.85f),
                    io.DisplaySize.y * 0.35f, positions, frame, clip.GetSkeleton(), contacts.contact);
    if (playing) frame = (frame + 1) % clip.FrameCount();

    ImGui::Render();
    glViewport(0, 0, surface->Width(), surface->Height());
    glClearColor(0.16f, 0.17f, 0.20f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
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
    motion::WriteGlbFile(a.glb, {motion::GltfAnimation{"history", &clip, {{"history", 0, clip.FrameCount()}}}});
    std::printf("wrote %s\n", a.glb.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"AinB Studio: action-driven human motion prediction (studio shell)"};
  StudioArgs a;
  app.add_option("CLIP", a.clip, "History clip (BVH / AMASS .npz); default: the built-in walk");
  app.add_flag("--headless", a.headless, "Render offscreen (OSMesa) even when a display exists");
  app.add_option("--screenshot", a.screenshot, "Write a PNG of the last frame");
  app.add_option("--glb", a.glb, "Export the loaded clip as glTF binary on exit");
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
