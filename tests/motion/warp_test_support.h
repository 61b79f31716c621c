// Helpers the warp tests share (tests/motion/test_turn_warp.cpp,
// tests/motion/test_tempo_warp.cpp).
#pragma once

#include <vector>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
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

}  // namespace ainb::test
