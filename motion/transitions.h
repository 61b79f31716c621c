// Non-learned transitions between a history and a target (the baselines the
// evaluation and the studio's compare view set against AinB-VAE), and clip
// concatenation.
#pragma once

#include <string>
#include <vector>

#include "motion/clip.h"

namespace ainb::motion {

enum class TransitionMethod {
  kInterpolation,    // LERP root translation, SLERP every joint's local rotation
  kInertialization,  // Bollo's quintic offset decay onto the target's first pose
  kHardCut,          // the target's first pose for every frame (cut at the start)
  kHold,             // the history's last pose for every frame (zero velocity, cut at the end)
};

// "interp", "inertialization", "hard_cut", "hold" (the metrics' method keys).
const char* TransitionMethodName(TransitionMethod method);
// Inverse of TransitionMethodName; throws Error listing the valid names.
TransitionMethod ParseTransitionMethod(const std::string& name);

// `frames` transition frames (>= 1) between `before` (>= 2 frames; its last
// frame is the last one before the transition) and `after` (>= 1 frame; its
// first frame follows the transition), on before's skeleton at before's fps.
// Frame k of the transition sits at time (k + 1) / fps after before's last
// frame. Throws Error on mismatched skeletons or too few frames.
Clip MakeTransition(TransitionMethod method, const Clip& before, const Clip& after, int frames);

// The clips one after another (same skeleton topology and fps; the first's
// skeleton and fps are kept). Throws Error when parts is empty or they differ.
Clip ConcatClips(const std::vector<const Clip*>& parts, const std::string& name = "clip");

// One component of Bollo's inertialization: the offset x(t) for t in
// [0, blend_s] starting at x0 with velocity v0 (1/s), decaying to 0 with zero
// velocity and acceleration at min(blend_s, -5 x0 / v0). v0 pointing away
// from zero is clamped to 0 (the blend must not overshoot). Exposed for tests.
float InertializeOffset(float x0, float v0, float blend_s, float t_s);

}  // namespace ainb::motion
