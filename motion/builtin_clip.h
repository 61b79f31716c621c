// A procedural history clip so the tool runs with nothing downloaded.
#pragma once

#include "motion/clip.h"

namespace ainb::motion {

// Parameters of the built-in walk.
struct BuiltinWalkParams {
  float duration_s = 6.0f;       // clip length
  float fps = 30.0f;
  float cycle_s = 1.1f;          // one full gait cycle (two steps)
  float turn_deg = 90.0f;        // total heading change, + = turn left
  float turn_start_s = 2.0f;     // the turn eases in and out over [start, end]
  float turn_end_s = 4.0f;
};

// A walk on the canonical skeleton that turns by turn_deg: legs, arms,
// pelvis and spine driven by phase functions, root translation found by
// keeping the stance foot planted (so the feet do not slide), the floor at
// y = 0. Deterministic: the same parameters give the same clip.
Clip MakeBuiltinWalk(const BuiltinWalkParams& params = {});

}  // namespace ainb::motion
