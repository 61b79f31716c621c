// Stage 2 on its own: AinB-VAE (optionally through the diversity sampler)
// generating transitions between a history and targets placed in the
// world. The predictor and the evaluation use it. Torch-free header.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/dataset.h"
#include "motion/join.h"

namespace ainb::ml {

struct GeneratedTransitions {
  std::vector<motion::Clip> transitions;  // one per target, T_b frames, world frame
  std::vector<motion::JoinGaps> raw_gaps; // the model's join mismatch before correction
  // With a contact head: per transition, its frames' contacts (T_b * 4,
  // 0/1, motion::FootJointSlot order); empty otherwise.
  std::vector<std::vector<uint8_t>> contacts;
};

class TransitionModel {
 public:
  // Loads AinB-VAE weights (and a sampler, "" = none). Throws motion::Error
  // naming the file when missing or not such a model.
  static std::unique_ptr<TransitionModel> Load(const std::string& vae_path, const std::string& sampler_path = "");
  ~TransitionModel();

  int TransitionFrames() const;
  int ContextFrames() const;     // T_s (= T_e)
  bool HasSampler() const;
  bool HasContactHead() const;
  std::string Variant() const;   // "ainb", "ainb_mhsa", "ainb_no_ofe"
  // 95th percentile of |heading change| across the training windows
  // (degrees), from the weights' metadata; NaN for models without it.
  float TrainingTurnRangeDeg() const;

  // One transition per target: history's last T_s frames and target s's
  // first T_e frames are the contexts (history >= T_s frames, targets >=
  // max(T_e, 2) frames, canonical skeleton, 30 fps, the target after the
  // history in the world). Batched; noise from `seed` (sample s of a seed
  // is the same whatever the batch). With the sampler, the targets share
  // one noise and take latent slots s mod L (DLow). correct_joins spreads
  // the join mismatch over the transition (motion::JoinTransition).
  GeneratedTransitions Generate(const motion::Clip& history, const std::vector<motion::Clip>& targets, motion::Gait gait,
                                uint64_t seed, bool use_sampler, bool correct_joins) const;

 private:
  TransitionModel();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ainb::ml
