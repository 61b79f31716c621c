// Helpers the warp tests share (tests/motion/test_turn_warp.cpp,
// tests/motion/test_tempo_warp.cpp).
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/kinematics.h"

namespace ainb::test {

// The built-in walk, straight ahead, `duration_s` long.
inline motion::Clip StraightWalk(float duration_s) {
  motion::BuiltinWalkParams p;
  p.turn_deg = 0.0f;
  p.duration_s = duration_s;
  return motion::MakeBuiltinWalk(p);
}

// Mean sliding (cm/s) of the frame pairs [first, last] of a clip.
inline float SlidingCmS(const motion::Clip& clip, int first, int last) {
  const std::vector<glm::vec3> g = motion::GlobalPositions(clip);
  const motion::ContactAnalysis a = motion::AnalyzeContacts(g, clip.FrameCount(), clip.Fps());
  return motion::SlidingOverPairs(a, g, clip.FrameCount(), clip.Fps(), first, last, false).mean_sliding_cm_s;
}

// The shared data at `root`, and up to 300 of its train split's gait
// windows (5 + t_b + 5 frames, every 40), shuffled by `rng` (which the
// caller goes on drawing from).
inline motion::Dataset LoadSharedData(const std::string& root) {
  motion::DatasetOptions o;
  o.root = root;
  return motion::LoadDataset(o);
}
inline std::vector<motion::ClipWindow> SomeTrainGaitWindows(const motion::Dataset& data, int t_b, std::mt19937& rng) {
  std::vector<motion::ClipWindow> windows = motion::InbetweenWindows(data, motion::Split::kTrain, 5, t_b, 5, 40);
  std::shuffle(windows.begin(), windows.end(), rng);
  windows.resize(std::min<size_t>(windows.size(), 300));
  return windows;
}

}  // namespace ainb::test
