// AinB-VAE configuration: plain data, torch-free (the CLI and model cards
// read it).
#pragma once

#include <cstdint>
#include <string>

namespace ainb::ml {

enum class VaeDecoder {
  kOwmCrossAttention,  // the full model: orientation-warping module + cross-attention decoder
  kSelfAttention,      // ablation "w. MHSA": plain self-attention decoder, no OWM
};

// How a card's Architecture line names the stance root; "<this>: yes" marks
// a model that has it (the evaluation report lists them as a departure).
constexpr const char* kStanceRootCardName = "root X/Z from the planted feet (stance root, ml::StanceRoot; not in the paper)";

// The largest VaeConfig::stance_residual_floor and stance_residual_smoothing
// (frames) a config may hold.
constexpr double kMaxStanceResidualFloor = 100.0;
constexpr int64_t kMaxStanceResidualSmoothing = 20;

struct VaeConfig {
  int64_t feature_dim = 147;  // motion::kFeatureDim
  int64_t t_s = 5, t_b = 40, t_e = 5;
  int64_t dim = 128, heads = 4, layers = 2, ffn = 256;
  int64_t latent = 64;
  int64_t period = 30;        // periodic encoding/bias period, frames (1 s)
  int64_t gaits = 4;          // Walk, Jog, Run, Step
  double dropout = 0.1;
  VaeDecoder decoder = VaeDecoder::kOwmCrossAttention;
  bool orientation_extractors = true;  // false: ablation "w.o. OFE"
  // Root translation decoded as an offset from the straight line between
  // the contexts (see AinbVaeImpl::Decode); false in the first models.
  bool root_residual = true;
  // A contact head: 4 foot-contact logits per transition frame (left
  // ankle, left toe, right ankle, right toe: motion::FootJointSlot order),
  // trained against the height/speed rule on the real frames. False in
  // older weights.
  bool contact_head = false;
  // The root's horizontal path from the planted feet (ml::StanceRoot,
  // weighted by the contact head's probabilities; needs contact_head):
  // a departure from the paper, off in every model before session 30.
  bool stance_root = false;
  // The stance root's share of the end residual every frame takes beyond
  // its unplanted time, >= 0 (ml::StanceRootParams says how it acts).
  // Absent in files before session 33, which decode with this default.
  double stance_residual_floor = 0.1;
  // ... and the half-width, in frames (0 to kMaxStanceResidualSmoothing), of the moving average those
  // per-frame shares go through first (0 = none), so the residual does not
  // land in one or two frames as a jump of the root. Absent before session
  // 33 (0).
  int64_t stance_residual_smoothing = 0;

  // "ainb" / "ainb_mhsa" / "ainb_no_ofe".
  std::string VariantName() const;
  std::string ToJson() const;
  // Empty when the stance root's settings are in range, else the reason
  // (one line, naming the setting).
  std::string StanceSettingsProblem() const;
  static VaeConfig FromJson(const std::string& json, const std::string& what);
};

}  // namespace ainb::ml
