// The studio application: ImGui panels over the renderer, the two-stage
// predictor on a worker thread, timeline, compare view, exports, sessions
// and the scripted mode. main.cpp only parses the command line.
#pragma once

#include <string>

namespace ainb::studio {

struct StudioOptions {
  std::string clip;              // history clip to open ("" / "builtin" = the built-in walk)
  std::string session;           // a session file to open instead
  std::string script;            // scripted mode: commands to run (see script.h)
  bool headless = false;         // offscreen (OSMesa) even with a display
  std::string screenshot;        // PNG of the last frame
  std::string glb, bvh;          // exports on exit (chosen sample, or the history)
  std::string stats;             // JSON of frame times on exit
  int exit_after = 0;            // frames to run (0 = until closed / script ends; offscreen default 2)
  int seek = -1;                 // start paused at this frame
  int width = 1280, height = 720;
  std::string model_dir;         // "" = ml::DefaultModelDir()
  std::string mdm, vae, sampler; // "" = <model_dir>/mdm.safetensors, ainb_vae_t40.safetensors, ainb_sampler.safetensors if present
  int threads = 0;               // torch threads for the worker (0 = cores - 1, at least 1)
  bool autosave = true;          // periodic autosave (off in scripted runs unless asked)
};

// Runs the studio until closed; returns the process exit code (non-zero
// when a script command fails). Throws motion::Error for fatal start-up
// problems (no GL context).
int RunStudio(const StudioOptions& options);

}  // namespace ainb::studio
