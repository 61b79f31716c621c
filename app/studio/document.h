// The studio's document: the loaded source clip, the session (settings,
// seeds, choices), the prediction as the models made it and as it is shown
// (through the foot lock), the display and compare clips, playback, the
// dirty flag and the exports. No UI, no GL, no worker: the panels are views
// over it, PredictionJobs (prediction_jobs.h) fills it, and it is tested with
// a fake predictor (tests/app/test_document.cpp).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/studio/playback.h"
#include "app/studio/session.h"
#include "ml/predictor.h"
#include "motion/clip.h"
#include "motion/contacts.h"
#include "renderer/clip_view.h"

namespace ainb::studio {

// Throws motion::Error("unknown gait '<name>' (valid: ...)").
motion::Gait GaitOrThrow(const std::string& name);

// What a prediction job hands back: the prediction and the session it was
// asked for.
struct JobOutput {
  enum class Kind { kPredict, kRetransition, kChain, kPlaceTarget } kind = Kind::kPredict;
  ml::Prediction prediction;
  StudioSession request;
  int prefix_frames = 0;   // kPredict: source frames before the history window
  uint64_t generation = 0; // the document's Generation() when the job started
  bool restores_session = false;  // kPredict re-running an opened session: the document stays clean
};

// A sample as the studio shows it: the source before the history window,
// then the prediction (history window + transition + target [+ more stages]).
struct DisplaySample {
  std::unique_ptr<motion::Clip> clip;
  std::vector<renderer::ClipSegment> segments;
  std::unique_ptr<renderer::PreparedClip> prepared;  // opaque (chosen)
  std::unique_ptr<renderer::PreparedClip> ghost;     // translucent (show all)
};

// The chosen sample's transition remade by a baseline from the models' own
// frames, drawn beside it, through the foot lock when the samples are (the
// same cleanup for both bodies, as `ainb eval --foot-lock` gives every
// method its `_lock` row).
struct CompareView {
  std::string method;  // "" = off
  std::unique_ptr<motion::Clip> clip;  // as drawn
  std::unique_ptr<renderer::PreparedClip> prepared;
  motion::SlidingStats sliding;      // its transition as drawn
  motion::SlidingStats raw_sliding;  // ... as the baseline made it
};

// One line of the Inspect panel's transition table: whose transition, and
// how its feet slide.
struct TransitionSlidingRow {
  std::string label;  // "AinB-VAE", "AinB-VAE raw", "<baseline>", "<baseline> raw"
  motion::SlidingStats sliding;
};

class StudioDocument {
 public:
  StudioDocument();  // the built-in walk, default session

  // ---- source and session ----
  // "builtin" or "" = the built-in walk. Throws motion::Error naming the
  // file; a bad file keeps the previous state.
  void LoadSource(const std::string& path);
  // Loads the session and its history; returns whether it had a prediction
  // to re-run (deterministic for its seeds: PredictionJobs::Open does).
  bool OpenSession(const std::string& path);
  void SaveSessionTo(const std::string& path);
  // The session as saved (has_prediction set from the document).
  StudioSession SessionToSave() const;
  const StudioSession& Session() const { return session_; }
  // For the panels' widgets: edit the fields in place, then MarkDirty().
  StudioSession& EditSession() { return session_; }
  // One setting from text, as the script's `set` and the CLI would give it:
  // samples, seed, steps, eta, guidance S|auto, turn DEG|random, distance M|auto,
  // gait, sampler on|off, foot_lock on|off, history. Refuses (not clamps) a
  // value outside its range (session.h), naming the setting and the range.
  // The action is checked against the models' vocabulary by the caller.
  void Set(const std::string& key, const std::string& value);
  const std::string& SourceName() const { return source_name_; }
  const std::string& SessionPath() const { return session_path_; }
  void ClearSessionPath() { session_path_.clear(); }
  bool Dirty() const { return dirty_; }
  void MarkDirty() { dirty_ = true; }
  void MarkClean() { dirty_ = false; }
  // Changes whenever the source is replaced or the prediction cleared: a job
  // started before must not apply its result.
  uint64_t Generation() const { return generation_; }

  // ---- history ----
  const motion::Clip& Source() const { return *source_; }
  std::pair<int, int> HistoryRange() const;  // first frame, count
  // Throws motion::Error when fewer than 5 frames precede "now".
  motion::Clip HistoryClip() const;
  // "now" (the history's last frame); only before predicting. -1 = the end.
  void SetNow(int frame);

  // ---- prediction ----
  bool HasPrediction() const { return prediction_.has_value(); }
  const ml::Prediction& Prediction() const { return *prediction_; }        // as shown
  const ml::Prediction& RawPrediction() const { return *raw_prediction_; } // the models' own
  int PrefixFrames() const { return prefix_frames_; }
  void ClearPrediction();
  // A finished job's result (ignored when Generation() moved on since it
  // started); returns whether it was applied.
  bool ApplyResult(JobOutput out);
  void SetFootLock(bool on);
  // Whether moving the target keeps the targets and regenerates only the
  // transitions: a prediction exists whose samples share every frame before
  // their last transition (one stage, or a chain continuing one sample).
  bool CanPlaceTarget() const;
  // The placement that puts the last stage's target start at
  // `ground_point`, relative to the frame before its transition (the
  // history's last frame without a chain); sets that stage's turn and
  // distance (StudioSession::LastPlacement: turn no longer random, distance
  // no longer automatic). Returns false (nothing changed) when the point
  // gives the same placement to 1 mm and 0.1 degree.
  bool PlaceTargetAt(const glm::vec3& ground_point);
  // The placement arrow's start and end (where the last stage's target's
  // first root goes and its heading) for the current settings;
  // transition_frames is the transition model's.
  motion::PlacedStart PlacementPreview(int transition_frames) const;
  // The root the last stage is placed from (the arrow's tail).
  glm::vec3 PlacementOrigin() const;

  // ---- display ----
  const std::vector<DisplaySample>& Display() const { return display_; }
  const CompareView& Compare() const { return compare_; }
  // The chosen sample's last transition and the compare ghost's, as drawn,
  // each followed by its raw figures while the foot lock is on (labels
  // "... (lock)" then); empty without a prediction.
  std::vector<TransitionSlidingRow> TransitionSlidingRows() const;
  // The chosen sample's clip (the source before predicting) and its view.
  const motion::Clip& Displayed() const;
  const renderer::PreparedClip& DisplayedPrepared() const;
  renderer::PreparedClip& SourcePrepared() { return *source_prepared_; }
  // Chooses a sample (clamped to the prediction's); throws without one.
  void Select(int sample);
  int Chosen() const { return session_.chosen_sample; }
  // "none", "interp" or "inertialization"; throws motion::Error otherwise.
  void SetCompare(const std::string& method);
  void SetShowAll(bool on);
  Playback& GetPlayback() { return playback_; }
  const Playback& GetPlayback() const { return playback_; }

  // ---- exports (what is shown: locked when the foot lock is on) ----
  // The chosen sample (all samples when show_all_samples), one animation
  // each, or one per segment; the source before predicting.
  void ExportGlb(const std::string& path, bool per_segment, renderer::BodyLibrary& bodies) const;
  void ExportBvh(const std::string& path) const;

 private:
  void RebuildDisplay();
  void RebuildCompare();
  // The source's frames before the history window (prefix_frames_; none
  // when 0), and a sample's frames (from its history on) after them: what
  // the display shows. One prefix serves every sample.
  std::optional<motion::Clip> Prefix() const;
  static motion::Clip Prefixed(const std::optional<motion::Clip>& prefix, const motion::Clip& frames, const std::string& name);
  void ApplyFootLock();  // prediction_ from raw_prediction_, then the display
  // Where the last stage is placed from: the source's history window (its
  // first and last frame), or with a chain the samples' frames up to the one
  // before their last transition.
  struct PlacementFrames {
    const motion::Clip* clip;
    int first, last;
  };
  PlacementFrames PlacementBase() const;

  std::unique_ptr<motion::Clip> source_;
  std::unique_ptr<renderer::PreparedClip> source_prepared_;
  std::string source_name_ = "built-in walk";
  StudioSession session_;
  bool dirty_ = false;
  std::string session_path_;
  uint64_t generation_ = 1;

  std::optional<ml::Prediction> raw_prediction_;
  std::optional<ml::Prediction> prediction_;
  int prefix_frames_ = 0;
  std::vector<DisplaySample> display_;
  CompareView compare_;
  Playback playback_{1, 30.0f};
};

}  // namespace ainb::studio
