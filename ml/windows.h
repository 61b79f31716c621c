// Training windows as tensors. ml-internal (torch).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "motion/join.h"

#include <torch/torch.h>

#include "ml/vae_config.h"
#include "motion/dataset.h"

namespace ainb::ml {

// In-betweening windows (T_s + T_b + T_e frames of gait clips) as the VAE
// and the sampler see them.
struct WindowTensor {
  torch::Tensor x;     // (N, T_s + T_b + T_e, feature_dim), normalised
  torch::Tensor gait;  // (N, gaits) one-hot
};

// Canonicalised on the last start frame only: the end keeps its heading
// relative to the start (the orientation change the model must learn).
WindowTensor BuildInbetweenWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                   const motion::FeatureStats& stats, const VaeConfig& c);

// Target windows as the MDM sees them: (N, length, feature_dim) normalised,
// each canonicalised on its first frame; labels receives each window's
// clip content as an index into `actions` (actions.size() when absent).
// `root`: the model's root encoding (stats describe that encoding).
torch::Tensor BuildTargetWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                 const motion::FeatureStats& stats, const std::vector<std::string>& actions, torch::Tensor& labels,
                                 motion::RootEncoding root);

// |heading change| in degrees an in-betweening window asks for: from its
// last start frame (first + t_s - 1) to its first end frame (first + t_s + t_b).
float InbetweenTurnDeg(const motion::Dataset& d, const motion::ClipWindow& w, int t_s, int t_b);

// Turn-balanced in-betweening windows: the windows of each heading-change
// bin (ml::HeadingBin: 0-45, 45-90, 90-180 degrees) repeated until the bin
// holds as many as the largest one, but no window more than max_repeat times
// in all (1 = the input unchanged). Deterministic: every window of a bin
// appears floor(target / n) times and the first target % n once more, so
// shuffle the input first. per_bin_before/after (3 each, may be null) receive
// the bin counts.
std::vector<motion::ClipWindow> BalanceTurns(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                             int t_s, int t_b, int max_repeat, std::vector<int>* per_bin_before,
                                             std::vector<int>* per_bin_after);

// "windows per heading-change bin (0-45 / 45-90 / 90-180 deg): a / b / c"
// plus ", balanced to ..." (max_repeat > 1) or " (not balanced)": the line a
// training log and model card give for BalanceTurns' counts.
std::string BalanceTurnsText(const std::vector<int>& per_bin_before, const std::vector<int>& per_bin_after, int max_repeat);

// Inference input of a transition model: the history's last t_s frames,
// t_b copies of its last frame (placeholders) and the target's first t_e
// frames, canonicalised on the last start frame and normalised. Appends
// (t_s + t_b + t_e) * kFeatureDim floats to `out`.
void AppendTransitionWindow(const motion::Clip& history, const motion::Clip& target, int t_s, int t_b, int t_e,
                            const motion::FeatureStats& stats, std::vector<float>& out);

// The fastest end rate of a copy slowed to a stop (TurnWarpedWindows): a
// walk's end context then moves at 0.3 m/s at most, as the faster action
// targets start.
constexpr float kMaxStopCopyRate = 0.25f;

// Pivot-turned copies of windows (motion::WarpTurn), training data that
// turns as far as prediction asks: `fraction` (>= 0) x
// the window count of copies of randomly ordered `windows` (below 1, a
// random share of them once; above, every window once or more), each a slice of its clip with a turn drawn uniformly from
// -max_turn_deg..max_turn_deg added over its t_b transition frames (the end
// context moves rigidly with it). The returned dataset holds one clip per
// copy (the source's labels and split); `out` receives their windows and
// `sources` (may be null) the window of `windows` each copy was made from.
// Windows with no frame to turn on (both feet down throughout) are left out;
// that depends on their contacts alone, so copying `sources` again at
// fraction 1 gives as many copies, with new turns.
// tempo_range > 0 (at most motion::kMaxTempoWarpRange): each copy is
// re-timed before it is turned (motion::WarpTempo): its transition drawn
// from a stretch of round(t_b (1 - tempo_range)) .. round(t_b (1 +
// tempo_range)) real frames (fewer where its clip ends first), uniformly;
// then every copy is kept, turned where it can be.
// stop_share > 0 (at most 1): after any re-timing, each copy is slowed to a
// stop (motion::SlowToStop over its transition frames, to an end rate drawn
// uniformly from motion::kMinStopRate..kMaxStopCopyRate) with this
// probability, where a foot is down as it stops; then every copy is kept,
// turned where it can be.
motion::Dataset TurnWarpedWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows, double fraction,
                                  float max_turn_deg, int t_s, int t_b, std::mt19937_64& rng,
                                  std::vector<motion::ClipWindow>& out, std::vector<motion::ClipWindow>* sources = nullptr,
                                  float tempo_range = 0.0f, float stop_share = 0.0f);

// One condition with an imposed turn, as prediction makes them: the start
// context of a random window of `windows` (its gait) and t_e frames (at
// least the placement's speed pairs + 1) of a random train-split clip of any
// content, placed by the predictor's rule (motion::PlaceTarget, the default
// distance) at a heading change drawn uniformly from
// -max_turn_deg..max_turn_deg.
struct ImposedTurnCondition {
  motion::ClipWindow window;  // the window whose start context is the history
  motion::Gait gait;
  motion::Clip history;       // t_s frames
  motion::Clip target;        // placed after the history in its world
  float turn_deg;
};
class ImposedTurnDraw {
 public:
  ImposedTurnDraw(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows, int t_s, int t_b, int t_e,
                  float max_turn_deg);
  bool Empty() const { return windows_.empty() || sources_.empty(); }
  ImposedTurnCondition Next(std::mt19937_64& rng) const;  // !Empty()

 private:
  const motion::Dataset& d_;
  const std::vector<motion::ClipWindow>& windows_;
  int t_s_, t_b_;
  float max_turn_deg_;
  int target_frames_;
  std::vector<int> sources_;
};

// Conditions with imposed turns, as prediction makes them, for a training
// term that has no real transition to follow (ml::StanceFootLoss):
// `count` ImposedTurnDraw conditions as inputs as AppendTransitionWindow
// makes them (placeholder middles).
WindowTensor BuildImposedTurnWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                     const motion::FeatureStats& stats, const VaeConfig& c, int count, float max_turn_deg,
                                     std::mt19937_64& rng);

// A model's normalised transition features (t_b frames, the canonical frame
// of the history's last frame) back in the world: denormalised, decoded on
// the history's skeleton, placed after the history; with correct_join the
// join mismatch with the history and the target is spread over it
// (motion::JoinTransition). `gaps` (may be null) receives the raw mismatch.
motion::Clip TransitionToWorld(std::vector<float> features, int t_b, const motion::Clip& history, const motion::Clip& target,
                               const motion::FeatureStats& stats, bool correct_join, motion::JoinGaps* gaps);

}  // namespace ainb::ml
