// Boundary correction for generated transitions: spreads the mismatch at
// both joins over the transition so the motion continues without a jump.
#pragma once

#include "motion/clip.h"

namespace ainb::motion {

struct JoinGaps {
  float start_m = 0.0f;  // root distance between the expected and the generated first frame
  float end_m = 0.0f;    // ... and between the generated last frame and the expected one
};

// `before` ends where the transition starts (its last two frames give the
// velocity to continue), `after` starts where it ends. The expected first
// frame is one step on from `before` at its own velocity, for the root and
// for every joint's local rotation alike (angular velocity), so pose and
// root stay consistent across the seam; the expected last frame is one step
// before `after` the same way. Root translation and rotations are offset by
// the start mismatch fading out and the end mismatch fading in (smoothstep
// weights). All clips share the
// transition's skeleton and need >= 2 frames. Returns the corrected clip
// and the gaps found.
Clip JoinTransition(const Clip& transition, const Clip& before, const Clip& after, JoinGaps* gaps = nullptr);

}  // namespace ainb::motion
