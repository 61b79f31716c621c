// The two-stage predictor: MDM generates the target motion for a future
// action, the target is placed relative to the history, AinB-VAE generates
// the transition in between. Torch-free header (app/ uses it).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ml/model_files.h"
#include "motion/clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/placement.h"
#include "motion/segment.h"

namespace ainb::ml {

// DDIM steps of a prediction unless told otherwise (`ainb predict`, the
// studio): on the validation split the MDM targets' FID_tr and skating at
// 20 steps stay within the 95% intervals of 50 steps, and their AF lies
// above them (scripts/ddim_sweep.sh; the sweeps are in the MDM's model
// card), at 2.5x less cost.
inline constexpr int kDefaultDiffusionSteps = 20;
// DDIM's noise (MdmSampleOptions::eta) unless told otherwise, everywhere
// (predictions, the studio, the evaluation, the bench): ancestral steps,
// chosen on the validation split (the MDM's model card, "DDIM noise":
// target skating 8.3% vs 11.3% deterministic, disjoint).
inline constexpr double kDefaultDdimEta = 1.0;
// Its range (MdmSampleOptions::eta): 0 = deterministic DDIM, 1 = the DDPM
// posterior's noise.
inline constexpr double kMinDdimEta = 0.0, kMaxDdimEta = 1.0;
// The CLI's and the studio's words for it.
inline constexpr const char* kDdimEtaHelp =
    "Noise of the MDM's DDIM steps (0 = deterministic, 1 = ancestral; default: the MDM card's choice; 1000 steps are "
    "DDPM, noisy anyway)";

struct PredictOptions {
  int samples = 10;            // S futures
  int diffusion_steps = kDefaultDiffusionSteps;  // DDIM steps; 1000 = full DDPM
  double ddim_eta = kDefaultDdimEta;  // DDIM's noise, [0, 1] (ml/mdm.h)
  // Classifier-free guidance scale for the MDM (>= 0; 1 = none). NaN: the
  // model's default (DefaultGuidance()); other values than 1 need a model
  // trained with a null action (SupportsGuidance()).
  double guidance = NAN;
  uint64_t seed = 0;           // everything random derives from it
  // Heading change of the target relative to the last history frame,
  // degrees (+ = left). NaN: each sample draws one uniformly from
  // [-max_random_turn_deg, max_random_turn_deg].
  float turn_deg = NAN;
  // NaN: the range seen in the transition model's training windows (95th
  // percentile of |heading change|, stored with the weights), else 90.
  float max_random_turn_deg = NAN;
  // Distance from the last history root to the target's first root,
  // metres. NaN: motion::DefaultPlacementDistanceM (the history's speed
  // ramping to the sample's target's over the transition, at least a third
  // of the gait's, along the arc of the sample's turn).
  float distance_m = NAN;
  int target_frames = 0;       // 0 = the MDM's window (60)
  bool use_sampler = true;     // use the diversity sampler when one is loaded
  // Spread the generated transition's mismatch at both joins over it
  // (motion::JoinTransition). The raw gaps are reported either way.
  bool correct_joins = true;
  // Progress: (stage "target" | "transition", step k, of n); return false to
  // cancel (Predict then throws PredictionCancelled).
  std::function<bool(const std::string&, int, int)> progress;
};

// The one typed cancellation (motion/error.h), under the predictor's name.
using PredictionCancelled = motion::Cancelled;

// A prediction's segments: history, transition, target (chains repeat
// transition / target); motion's one segment type.
using PredictedSegment = motion::Segment;

struct PredictedSample {
  motion::Clip clip;                 // history + transition + target, world frame, 30 fps
  std::vector<PredictedSegment> segments;  // in order; chains repeat transition/target
  int history_frames = 0, transition_frames = 0, target_frames = 0;
  float turn_deg = 0.0f;             // the placement's heading change
  float distance_m = 0.0f;           // the placement's distance
  float transition_heading_change_deg = 0.0f;  // measured across the transition
  motion::SlidingStats transition_sliding;      // feet during the transition
  float raw_start_gap_m = 0.0f, raw_end_gap_m = 0.0f;  // the model's join mismatch before correction
  // The models' own foot contacts (contact heads, ml/contact_head.h):
  // clip.FrameCount() * 4, 0/1 in the frames a model with a head made,
  // kNoContactEstimate elsewhere (the history, frames of a model without
  // one); empty when no model estimated any.
  std::vector<uint8_t> model_contact;
  // The last target as the model made it, before its placement (frame 0
  // about canonical): WithTargetPlaced places this anew, so that a moved
  // target is bit for bit the one a prediction at the new placement makes.
  // Empty: the placed frames are moved instead.
  std::optional<motion::Clip> target_as_made;
};
inline constexpr uint8_t kNoContactEstimate = 255;

// Writes `part` (frames * 4 contacts) at frame `first` of `all`, a clip's
// model contacts of `total` frames, creating it kNoContactEstimate
// everywhere on first use; an empty part changes nothing.
void PlaceContacts(std::vector<uint8_t>& all, int total, int first, const std::vector<uint8_t>& part);
// Where the foot lock's contacts come from: the lock's rule everywhere
// (motion::LockContacts), the models' contact heads where they made the
// frames (the rule elsewhere), or a contact wherever either says so.
enum class LockContactSource { kRule, kModel, kEither };
// "rule", "model", "either"; Parse throws motion::Error listing them.
const char* LockContactSourceName(LockContactSource s);
LockContactSource ParseLockContactSource(const std::string& name);
// The default of `ainb predict`, `ainb eval` and the studio, chosen on the
// validation split (README "Learned contacts"): the rule, which held feet
// better than the heads' contacts.
inline constexpr LockContactSource kDefaultLockContacts = LockContactSource::kRule;

// The contacts the foot lock of a clip uses: model_contact (frames * 4 or
// empty) combined with the lock's rule as `source` says.
std::vector<uint8_t> LockContactsWith(const motion::Clip& clip, const std::vector<uint8_t>& model_contact,
                                      const motion::FootLockParams& params = {},
                                      LockContactSource source = kDefaultLockContacts);
// The foot lock of a sample (motion::LockFeet after its history) with
// LockContactsWith(its clip, its model_contact, params, source).
motion::FootLockResult LockSample(const PredictedSample& sample, const motion::FootLockParams& params = {},
                                  LockContactSource source = kDefaultLockContacts);

// Whether every sample has the same frames before its last transition
// (a one-stage prediction's samples do, and those of Continue, which all
// continue one sample; PredictChain's do not).
bool SharedHistory(const std::vector<PredictedSample>& samples);
// The sample's last transition segment (index into segments) when a target
// follows it, else -1.
int LastTransitionSegment(const PredictedSample& sample);
// The sample with its last target moved to `placement`, relative to the
// frame before its last transition (motion::PlaceTarget: the target's own
// motion kept, only its root placed anew); the transition's frames are left
// as they were, for Predictor::Retransition to regenerate. Throws
// motion::Error when the sample has no transition followed by a target.
PredictedSample WithTargetPlaced(const PredictedSample& sample, const motion::TargetPlacement& placement);
// The placement a prediction with these settings gives the sample's last
// target, as Predict places it: turn_deg NaN = the sample's own turn (a
// drawn turn stays), distance_m NaN = the default distance for `gait`
// (motion::DefaultPlacementDistanceM from the ends' speeds and the turn), so
// that a target moved with WithTargetPlaced to it is where a prediction at
// those settings puts it. Throws motion::Error as WithTargetPlaced does.
motion::TargetPlacement PlacementFor(const PredictedSample& sample, float turn_deg, float distance_m, motion::Gait gait);

struct Prediction {
  std::vector<PredictedSample> samples;
  double mdm_ms = 0.0, vae_ms = 0.0, total_ms = 0.0;
  double mdm_flops = 0.0;            // denoiser FLOPs spent (bench)
  std::string future_action;
  motion::Gait transition_gait = motion::Gait::kWalk;
};

class Predictor {
 public:
  // Loads both models (safetensors with their metadata). Throws
  // motion::Error naming the file when missing or malformed.
  // sampler_path may be "" (prior sampling only).
  static std::unique_ptr<Predictor> Load(const std::string& mdm_path, const std::string& vae_path,
                                         const std::string& sampler_path = "");
  virtual ~Predictor() = default;

  // The MDM's future-action vocabulary.
  virtual const std::vector<std::string>& Actions() const = 0;
  // Throws motion::Error naming the action and listing the valid ones unless
  // Actions() has it.
  void RequireAction(const std::string& action) const;
  virtual int TransitionFrames() const = 0;
  virtual int ContextFrames() const = 0;  // T_s (= T_e)
  // The longest target the MDM makes (its window, frames); a target is
  // ContextFrames() .. TargetFrames() long (PredictOptions::target_frames).
  virtual int TargetFrames() const = 0;
  virtual bool HasSampler() const = 0;
  // Whether the MDM was trained for classifier-free guidance, and the scale
  // PredictOptions::guidance = NaN uses (1 when it was not).
  virtual bool SupportsGuidance() const = 0;
  virtual double DefaultGuidance() const = 0;
  // The default turn range (degrees) PredictOptions::max_random_turn_deg = NaN uses.
  virtual float DefaultTurnRangeDeg() const = 0;

  // One stage: history (canonical skeleton, 30 fps, >= ContextFrames frames)
  // -> S futures. Throws motion::Error for an unknown action (listing the
  // valid ones) or a short history; PredictionCancelled when cancelled.
  virtual Prediction Predict(const motion::Clip& history, const std::string& future_action, motion::Gait gait,
                             const PredictOptions& options) = 0;
  // Stage 2 alone, into targets the caller made (each in its own frame, 30
  // fps, at least ContextFrames() frames, on the history's skeleton): one
  // sample per target, placed as Predict places the MDM's (the options'
  // turn, distance and seed; options.samples is not used). Throws
  // motion::Error as Predict does, or naming the target that cannot be used.
  virtual Prediction PredictTo(const motion::Clip& history, const std::vector<motion::Clip>& targets, motion::Gait gait,
                               const PredictOptions& options) = 0;
  // A new transition for a sample's last transition (same target, same
  // length), with another gait and/or noise seed; the earlier segments are
  // kept. Throws motion::Error when the sample has no transition + target.
  virtual PredictedSample Retransition(const PredictedSample& sample, motion::Gait gait, uint64_t seed,
                                       const PredictOptions& options) = 0;
  // New transitions for every sample (as Retransition), targets kept: one
  // batch through the transition model when the samples share their history
  // (SharedHistory; the noise is `seed`'s and the diversity
  // sampler's latents are spread over the samples as in Predict), else
  // Retransition(sample i, gait, seed + i). Deterministic for the same input.
  virtual std::vector<PredictedSample> RetransitionAll(const std::vector<PredictedSample>& samples, motion::Gait gait,
                                                       uint64_t seed, const PredictOptions& options);
  // One more stage after a sample: options.samples continuations of it, with
  // its segments followed by the new transition and target.
  Prediction Continue(const PredictedSample& from, const std::string& future_action, motion::Gait gait,
                      const PredictOptions& options);
  // Several stages in a row: each sample's output is the next stage's
  // history (sample i continues sample i).
  Prediction PredictChain(const motion::Clip& history,
                          const std::vector<std::pair<std::string, motion::Gait>>& stages, const PredictOptions& options);
};

// The model folder: $AINB_MODEL_DIR, else the repository's assets/models.
std::string DefaultModelDir();

// The predictor's files: each explicit path as given, else the folder's
// (dir "" = DefaultModelDir()). The sampler is "" when disabled, or when it
// was not named and the folder has none.
struct PredictorFiles {
  std::string mdm, vae, sampler;
};
PredictorFiles ResolvePredictorFiles(const std::string& dir, const std::string& mdm, const std::string& vae,
                                     const std::string& sampler, bool use_sampler = true);

}  // namespace ainb::ml
