// Runs a studio script (script.h) over the document and the prediction
// jobs, one UI frame at a time. The few commands that need the window
// (screenshot, filmstrip) go to a ScriptHost, so the runner is tested
// without one.
#pragma once

#include <string>
#include <vector>

#include "app/studio/document.h"
#include "app/studio/prediction_jobs.h"
#include "app/studio/script.h"

namespace ainb::studio {

class ScriptHost {
 public:
  virtual ~ScriptHost() = default;
  // Writes the next frame's screen to `path` (the runner waits one frame).
  virtual void Screenshot(const std::string& path) = 0;
  virtual void Filmstrip(const std::string& path) = 0;
  // The body exports skin.
  virtual renderer::BodyLibrary& Bodies() = 0;
};

class ScriptRunner {
 public:
  // `source` names the script in messages ("<source>:<line>: ...").
  ScriptRunner(std::string source, std::vector<ScriptCommand> commands, StudioDocument& doc, PredictionJobs& jobs,
               ScriptHost& host);
  // Runs commands until one needs frames to pass (`frames`, `wait`,
  // `screenshot`); call once per UI frame. Returns false when the script is
  // finished. Throws motion::Error("<source>:<line>: ...") on a failing
  // command, and when a job failed and the next command is not
  // `expect_state failed`.
  bool Step();
  bool QuitRequested() const { return quit_; }

 private:
  void Run(const ScriptCommand& c);

  std::string source_;
  std::vector<ScriptCommand> commands_;
  StudioDocument& doc_;
  PredictionJobs& jobs_;
  ScriptHost& host_;
  size_t pos_ = 0;
  int wait_frames_ = 0;
  bool waiting_ = false;
  bool quit_ = false;
};

}  // namespace ainb::studio
