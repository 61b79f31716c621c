// A studio session: what to reload (history file and "now"), the prediction
// parameters and seeds, the chosen sample and view options. Saved as JSON;
// predictions are deterministic for a seed, so reopening re-runs them rather
// than storing motion. Plain data + file IO, no UI.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ml/predictor.h"

namespace ainb::studio {

// Where a stage's targets go, relative to the frame before its transition
// (motion/placement.h): the ranges are kTurnRange and kDistanceRange below.
struct StagePlacement {
  bool random_turn = false;    // true: each sample draws its heading change
  float turn_deg = 0.0f;       // target heading change (when !random_turn)
  bool auto_distance = true;   // distance from the ends' speeds (the gait's as a floor) and the turn (motion::DefaultPlacementDistanceM)
  float distance_m = 1.6f;     // when !auto_distance
};

// A stage chained after the prediction: continues sample `from_sample` of
// the stage before it, placed and (when regenerated) transitioned as its own
// fields say, so that reopening a session makes the frames it showed.
struct ChainedStage {
  std::string action;       // future action (model vocabulary)
  std::string gait = "Walk";  // Walk / Jog / Run / Step
  uint64_t seed = 1;
  int from_sample = 0;
  StagePlacement placement;  // a session file without it: the session's own
  uint64_t transition_seed = 0;  // > 0: its transitions regenerated with this seed
  std::string transition_gait;   // non-empty: regenerated with this gait
};

// A setting's closed range. Contains() is false for NaN.
template <typename T>
struct SettingRange {
  T lo, hi;
  bool Contains(T v) const { return v >= lo && v <= hi; }
  // "lo..hi".
  std::string Text() const;
};
// The ranges of the settings, one place for the UI's sliders, the script's
// `set` and the session reader.
inline constexpr SettingRange<int> kHistoryFramesRange{5, 1800};
inline constexpr SettingRange<int> kSamplesRange{1, 32};
inline constexpr SettingRange<int> kStepsRange{1, 1000};
inline constexpr SettingRange<float> kGuidanceRange{0.0f, 10.0f};
inline constexpr SettingRange<float> kEtaRange{static_cast<float>(ml::kMinDdimEta), static_cast<float>(ml::kMaxDdimEta)};
// The noise a session file without "ddim_eta" was sampled with: such files
// predate the setting, when every DDIM step was deterministic, so they
// reopen as they were made rather than with today's default.
inline constexpr float kEtaOfSessionsBeforeNoise = 0.0f;
inline constexpr SettingRange<float> kTurnRange{-180.0f, 180.0f};
inline constexpr SettingRange<float> kDistanceRange{0.0f, 20.0f};

struct StudioSession {
  std::string history_path = "builtin";  // a BVH / npz / glb path, or "builtin"
  int history_end_frame = -1;  // "now": last history frame of the loaded clip; -1 = its last frame
  int history_frames = 30;     // history shown before "now" (the model reads its last 5); kHistoryFramesRange
  std::string action;          // "" = the model's first action
  std::string gait = "Walk";   // transition gait
  int samples = 5;             // kSamplesRange
  uint64_t seed = 1;
  int diffusion_steps = ml::kDefaultDiffusionSteps;  // kStepsRange
  // The steps' noise, kEtaRange (0 = deterministic DDIM, 1 = ancestral; ml/mdm.h).
  float ddim_eta = static_cast<float>(ml::kDefaultDdimEta);
  bool auto_guidance = true;   // the MDM's default classifier-free guidance scale
  float guidance = 1.5f;       // when !auto_guidance, kGuidanceRange (1 = none)
  StagePlacement placement;    // the first stage's
  bool use_sampler = true;     // the diversity sampler, when one is loaded
  bool foot_lock = true;       // planted feet held after the history (motion/foot_lock.h)
  uint64_t transition_seed = 0;  // > 0: the first stage's transitions regenerated with this seed (targets kept)
  std::string transition_gait;   // non-empty: ... regenerated with this gait
  std::vector<ChainedStage> chain;
  bool has_prediction = false; // re-run the prediction on open
  int chosen_sample = 0;
  bool show_all_samples = false;
  std::string compare = "none";  // none / interp / inertialization

  // The last stage (the last chained one, else the first): the one the
  // placement controls, a live target move and new transitions act on.
  StagePlacement& LastPlacement() { return chain.empty() ? placement : chain.back().placement; }
  const StagePlacement& LastPlacement() const { return chain.empty() ? placement : chain.back().placement; }
  uint64_t& LastTransitionSeed() { return chain.empty() ? transition_seed : chain.back().transition_seed; }
  std::string& LastTransitionGait() { return chain.empty() ? transition_gait : chain.back().transition_gait; }
  const std::string& LastGait() const { return chain.empty() ? gait : chain.back().gait; }
  uint64_t LastSeed() const { return chain.empty() ? seed : chain.back().seed; }
};

// Throws motion::Error when a value is outside its range (NaN included): a
// session is never written that could not be read back.
std::string SessionToJson(const StudioSession& session);
// Throws motion::Error("<what>: <problem>") on malformed JSON, wrong types or
// out-of-range values. Missing keys keep their defaults.
StudioSession SessionFromJson(const std::string& json, const std::string& what);
// Atomic write (temp file + rename); throws motion::Error naming the path.
void SaveSession(const std::string& path, const StudioSession& session);
StudioSession LoadSession(const std::string& path);

// Where the studio keeps its autosave and recent files:
// $AINB_STATE_DIR, else $XDG_STATE_HOME/ainb, else ~/.local/state/ainb.
std::string StateDir();
std::string AutosavePath();  // StateDir()/autosave.json

// What may happen to the autosave file. While a restore from it is offered
// and not answered, it is neither replaced (the user's edits meanwhile are
// autosaved only once it is answered) nor removed at exit: quitting or
// closing the window without answering keeps it for the next start.
struct AutosavePolicy {
  bool restore_offered = false;  // the prompt is showing, unanswered
  bool MayWrite() const { return !restore_offered; }
  bool MayRemoveOnExit(bool clean_exit) const { return clean_exit && !restore_offered; }
};

// Most recent first, at most kMaxRecent, existing entries moved to the front.
constexpr int kMaxRecent = 8;
std::vector<std::string> LoadRecentFiles();  // missing or malformed file: empty
void AddRecentFile(const std::string& path); // best effort: IO errors ignored

}  // namespace ainb::studio
