// Subcommands of the `ainb` CLI. Each registers itself on the CLI11 app and
// runs through a plain function that returns the process exit code.
#pragma once

#include <string>

#include "motion/clip.h"
#include "motion/import.h"

namespace CLI {
class App;
}

namespace ainb::cli {

// How every command that reads a clip reads it (--joint-map, --unit).
struct ClipReadArgs {
  std::string joint_map;  // JSON joint map for unknown BVH skeletons ("" = built-in tables / guessing)
  std::string unit = "auto";  // BVH length unit (motion::BvhUnitNames)
  bool accept_retarget_error = false;  // motion::ImportOptions::accept_retarget_error
};
void AddClipReadOptions(CLI::App* cmd, ClipReadArgs* args);

// "builtin" (or "builtin:walk") names the built-in history clip; anything
// else is a file read by motion::ImportClip, resampled to 30 fps with
// resample_to_30.
motion::ImportedClip LoadClipArg(const std::string& arg, const ClipReadArgs& read, bool resample_to_30);

// Throws motion::FileError naming `out` when it is the same file as the
// input clip `in` (a path, or "builtin"): an output never replaces its input.
void RefuseOverwritingInput(const std::string& out, const std::string& in);

void AddInfoCommand(CLI::App& app);
void AddConvertCommand(CLI::App& app);
void AddBenchCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddPredictCommand(CLI::App& app);
void AddTrainCommand(CLI::App& app, int argc, char** argv);
void AddEvalCommand(CLI::App& app, int argc, char** argv);

}  // namespace ainb::cli
