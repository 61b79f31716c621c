// Self-distilled transitions: training windows made of a model's own
// transitions through the foot lock (VaeTrainOptions::lock_distill).
// ml-internal.
#pragma once

#include <random>
#include <vector>

#include "ml/transition_model.h"
#include "motion/dataset.h"

namespace ainb::ml {

// What LockDistilledWindows made, for the training log and the model card.
// Sliding as the evaluation measures it (ml::MeasureJoinedFeet: the
// transition and its two seams, cm/s), mean over the copies.
struct LockDistillStats {
  int windows = 0;
  double raw_sliding_cm_s = 0.0;     // the model's transitions, join-corrected
  double locked_sliding_cm_s = 0.0;  // the same through the lock (the training targets)
  double unreachable_share = 0.0;    // of the copies' transition frames, either leg out of reach
};

// `count` conditions as prediction makes them (ml::ImposedTurnDraw: a
// start context of `windows`, a placed t_e-frame target from any train
// clip, turns up to max_turn_deg either way), each given one transition of
// `model` (a prior sample, joins corrected, as ainb predict makes it) that
// then goes through the foot lock with both contexts fixed and the rule's
// contacts (motion::LockFeet's defaults, as the product writes it). The
// copies are training windows whose transition keeps its feet where the
// model alone slides them. Returns one clip of t_s + t_b + t_e frames per
// condition (the history's labels and split); `out` receives their windows.
// The model's contexts must be t_s and t_e frames, its transitions t_b.
motion::Dataset LockDistilledWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                     const TransitionModel& model, int t_s, int t_b, int t_e, int count,
                                     float max_turn_deg, std::mt19937_64& rng, std::vector<motion::ClipWindow>& out,
                                     LockDistillStats* stats = nullptr);

}  // namespace ainb::ml
