// ainb-studio: the desktop studio (see studio_app.h). Parses the command
// line; the application lives in studio_app.cpp.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/studio/studio_app.h"
#include "ml/predictor.h"
#include "ml/runtime.h"
#include "motion/temp_cleanup.h"
#include "motion/error.h"

int main(int argc, char** argv) {
  ainb::motion::RemoveTempFilesOnSignals();  // no OUT.tmp-* left by Ctrl+C or kill
  CLI::App app{"AinB Studio: action-driven human motion prediction (load a history, choose actions, predict, inspect, export)"};
  app.name("ainb-studio");  // not argv[0], which is wherever the binary was built
  ainb::studio::StudioOptions a;
  bool no_autosave = false;
  app.add_option("CLIP", a.clip, "History clip (BVH / AMASS .npz / .glb); default: the built-in walk");
  app.add_option("--session", a.session, "Open a saved session (.json) instead of a clip");
  app.add_option("--script", a.script, "Scripted mode: run the commands in FILE (load, predict, seek, export, ...), then quit");
  app.add_flag("--headless", a.headless, "Render offscreen (OSMesa) even when a display exists");
  app.add_option("--screenshot", a.screenshot, "Write a PNG of the last frame");
  app.add_option("--glb", a.glb, "Export the shown clip (the chosen sample after a prediction) as glTF binary on exit");
  app.add_option("--bvh", a.bvh, "Export the shown clip as BVH on exit");
  app.add_option("--stats", a.stats, "Write frame-time statistics (JSON) on exit");
  app.add_option("--seek", a.seek, "Start paused at this frame");
  app.add_option("--exit-after", a.exit_after, "Quit after N frames (0 = until closed or the script ends; offscreen default 2)");
  app.add_option("--width", a.width, "Window/offscreen width")->check(CLI::Range(64, 8192));
  app.add_option("--height", a.height, "Window/offscreen height")->check(CLI::Range(64, 8192));
  app.add_option("--models", a.model_dir, "Model folder (default assets/models or $AINB_MODEL_DIR)");
  app.add_option("--mdm", a.mdm, std::string("MDM weights (default MODELS/") + ainb::ml::kMdmFile + ")");
  app.add_option("--vae", a.vae, std::string("AinB-VAE weights (default MODELS/") + ainb::ml::PredictionVaeFile() + ")");
  app.add_option("--sampler", a.sampler,
                 std::string("Diversity sampler weights (default MODELS/") + ainb::ml::kSamplerFile + " when present)");
  app.add_option("--threads", a.threads, "CPU threads for the prediction worker (0 = cores - 1)")->check(CLI::Range(0, ainb::ml::kMaxThreads));
  app.add_flag("--no-autosave", no_autosave, "Do not autosave the session (also the default in scripted and offscreen runs)");
  CLI11_PARSE(app, argc, argv);
  a.autosave = !no_autosave && a.script.empty() && !a.headless;
  try {
    return ainb::studio::RunStudio(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ainb-studio: error: %s\n", ainb::motion::PrintableText(e.what()).c_str());
    return 1;
  }
}
