#include "app/studio/script_runner.h"

#include <algorithm>
#include <cstdio>

#include "motion/error.h"

namespace ainb::studio {

ScriptRunner::ScriptRunner(std::string source, std::vector<ScriptCommand> commands, StudioDocument& doc, PredictionJobs& jobs,
                           ScriptHost& host)
    : source_(std::move(source)), commands_(std::move(commands)), doc_(doc), jobs_(jobs), host_(host) {}

bool ScriptRunner::Step() {
  if (wait_frames_ > 0) {
    --wait_frames_;
    return true;
  }
  if (waiting_) {
    if (jobs_.Busy()) return true;
    waiting_ = false;
  }
  while (pos_ < commands_.size()) {
    const ScriptCommand& c = commands_[pos_++];
    // `wait` lets a failure surface at the command after it (so that
    // `wait` + `expect_state failed` accepts it however fast the job fails).
    if (jobs_.Failure() && c.verb != "expect_state" && c.verb != "wait")
      throw motion::Error(source_ + ":" + std::to_string(c.line) + ": the last job failed: " + *jobs_.Failure());
    try {
      Run(c);
    } catch (const motion::Cancelled&) {
      throw;
    } catch (const std::exception& e) {
      const std::string where = source_ + ":" + std::to_string(c.line) + ": ";
      const std::string what = e.what();
      throw motion::Error(what.rfind(where, 0) == 0 ? what : where + what);
    }
    if (wait_frames_ > 0 || waiting_ || quit_) return true;
  }
  if (jobs_.Failure()) throw motion::Error(source_ + ": the last job failed: " + *jobs_.Failure());
  return false;
}

void ScriptRunner::Run(const ScriptCommand& c) {
  auto arg_int = [&](size_t i) {
    try {
      size_t used = 0;
      const int v = std::stoi(c.args.at(i), &used);
      if (used == c.args[i].size()) return v;
    } catch (const std::exception&) {
    }
    throw motion::Error("'" + c.verb + "' expects a number, got '" + c.args.at(i) + "'");
  };
  std::printf("script:%d: %s", c.line, c.verb.c_str());
  for (const auto& a : c.args) std::printf(" %s", a.c_str());
  std::printf("\n");
  const std::string& v = c.verb;
  Playback& playback = doc_.GetPlayback();
  if (v == "load") jobs_.Load(doc_, c.args[0]);
  else if (v == "now") doc_.SetNow(arg_int(0));
  else if (v == "history") doc_.Set("history", c.args[0]);
  else if (v == "set") {
    if (c.args[0] == "action") {
      const auto& acts = jobs_.Actions();
      if (std::find(acts.begin(), acts.end(), c.args[1]) == acts.end())
        throw motion::Error("the model has no action '" + c.args[1] + "'");
      doc_.EditSession().action = c.args[1];
      doc_.MarkDirty();
    } else {
      doc_.Set(c.args[0], c.args[1]);
      // As the Turn / Distance controls: a prediction's last stage moves live.
      if ((c.args[0] == "turn" || c.args[0] == "distance") && doc_.CanPlaceTarget()) jobs_.StartPlaceTarget(doc_);
    }
  } else if (v == "predict") jobs_.StartPredict(doc_);
  else if (v == "wait") waiting_ = true, jobs_.Poll(doc_);
  else if (v == "cancel") jobs_.Cancel();
  else if (v == "retransition") jobs_.StartRetransition(doc_, c.args.empty() ? "" : c.args[0]);
  else if (v == "chain") jobs_.StartChain(doc_, c.args[0], c.args[1]);
  else if (v == "place") {
    // A target move as Ctrl+drag makes it: a ground point (x z, metres).
    auto arg_float = [&](size_t i) {
      try {
        size_t used = 0;
        const float f = std::stof(c.args.at(i), &used);
        if (used == c.args[i].size()) return f;
      } catch (const std::exception&) {
      }
      throw motion::Error("'place' expects a number, got '" + c.args.at(i) + "'");
    };
    if (doc_.PlaceTargetAt(glm::vec3(arg_float(0), 0.0f, arg_float(1))) && doc_.CanPlaceTarget()) jobs_.StartPlaceTarget(doc_);
  } else if (v == "select") doc_.Select(arg_int(0));
  else if (v == "show_all") doc_.SetShowAll(c.args[0] == "on");
  else if (v == "compare") doc_.SetCompare(c.args[0]);
  else if (v == "seek") {
    playback.Seek(arg_int(0));
    playback.Pause();
  } else if (v == "play") playback.Play();
  else if (v == "pause") playback.Pause();
  else if (v == "frames") wait_frames_ = std::max(arg_int(0), 0);
  else if (v == "export_glb") doc_.ExportGlb(c.args[0], c.args.size() > 1 && c.args[1] == "segments", host_.Bodies());
  else if (v == "export_bvh") doc_.ExportBvh(c.args[0]);
  else if (v == "screenshot") host_.Screenshot(c.args[0]), wait_frames_ = 1;
  else if (v == "filmstrip") host_.Filmstrip(c.args[0]);
  else if (v == "save") doc_.SaveSessionTo(c.args[0]);
  else if (v == "open") jobs_.Open(doc_, c.args[0]);
  else if (v == "expect_samples") {
    const int want = arg_int(0), got = doc_.HasPrediction() ? static_cast<int>(doc_.Prediction().samples.size()) : 0;
    if (want != got) throw motion::Error("expected " + std::to_string(want) + " samples, have " + std::to_string(got));
  } else if (v == "expect_state") {
    const std::string got = jobs_.Failure() || jobs_.State() == JobState::kFailed ? "failed" : doc_.HasPrediction() ? "done" : "idle";
    if (got != c.args[0])
      throw motion::Error("expected state " + c.args[0] + ", have " + got + (jobs_.Failure() ? " (" + *jobs_.Failure() + ")" : ""));
    jobs_.ClearFailure();  // seen
  } else if (v == "quit") quit_ = true;
}

}  // namespace ainb::studio
