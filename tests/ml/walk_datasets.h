// In-memory datasets of built-in walks (train split) for the window tests.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "motion/builtin_clip.h"
#include "motion/dataset.h"

namespace ainb::ml::test_data {

// One train-split Walk clip per heading change in `turns_deg`, each
// `duration_s` long and turning over [turn_start_s, turn_end_s] (NaN: the
// built-in walk's own turn timing).
inline motion::Dataset BuiltinWalks(const std::vector<float>& turns_deg, float duration_s, float turn_start_s = NAN,
                                    float turn_end_s = NAN) {
  motion::Dataset d;
  d.root = "memory";
  for (size_t i = 0; i < turns_deg.size(); ++i) {
    motion::BuiltinWalkParams p;
    p.duration_s = duration_s;
    p.turn_deg = turns_deg[i];
    if (!std::isnan(turn_start_s)) p.turn_start_s = turn_start_s;
    if (!std::isnan(turn_end_s)) p.turn_end_s = turn_end_s;
    d.clips.push_back(motion::DatasetClip{"walk_" + std::to_string(i), "dataset-1", "walk", "normal", motion::Gait::kWalk,
                                          motion::Split::kTrain, motion::MakeBuiltinWalk(p)});
  }
  return d;
}

}  // namespace ainb::ml::test_data
