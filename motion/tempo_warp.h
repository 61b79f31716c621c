// Tempo warping: training data whose transition covers more or less real
// motion than its frame count.
//
// A real in-betweening window's end context is where the performer got to
// in exactly t_b frames. A prediction's target is placed by a rule
// (motion/placement.h), so its transition must often cover more or less
// ground, or arrive in another step phase: on validation, moving the end
// context of real T40 windows 10 frames later raises AinB-VAE's sliding
// from 17 to 31 cm/s. WarpTempo makes real transitions of such windows: the
// transition's frames are resampled in time from a longer or shorter
// stretch of the real clip. A foot that is planted in the real motion stays
// planted (resampling in time does not move it), so the copy walks faster
// or slower with real steps, never by sliding.
#pragma once

#include "motion/clip.h"

namespace ainb::motion {

// The longest re-timing VaeTrainOptions::tempo_warp asks for: a transition
// drawn from t_b x (1 - r) .. t_b x (1 + r) real frames.
constexpr float kMaxTempoWarpRange = 0.5f;

// Frames [0, first) of `clip` unchanged, then `count` frames sampled from
// the stretch [first, first + span) of it, then its frames from first + span
// on unchanged (the result has FrameCount() - span + count frames). Output
// frame first + k (k = -1 .. count) is the clip at time
//   first - 1 + (count + 1) u + (span - count) (3u^2 - 2u^3),  u = (k + 1) / (count + 1),
// so it meets the real frames at both ends with the real speed (the time
// map's slope is 1 there) and is fastest or slowest in the middle. Root
// translations are interpolated linearly, rotations by slerp. Throws Error
// unless 1 <= count, 1 <= span, first >= 1, first + span < FrameCount() and
// span > count - 2 (count + 1) / 3 (below it time would run backwards).
Clip WarpTempo(const Clip& clip, int first, int count, int span);

// The slowest end rate SlowToStop takes: the end context then moves at a
// twentieth of the real speed (an action target's first frames: 0.02-0.3
// m/s against a walk's 1.2).
constexpr float kMinStopRate = 0.05f;

// Training data that slows to a stop: the shared mocap's gait windows never
// do (no train Jog window ends below half its start speed; 75 of 8750 Walk
// windows), yet most action targets start standing (median first-frame
// speed 0.02-0.3 m/s). Frames [0, first) of `clip` unchanged; from there time
// slows smoothly, its rate falling from 1 at frame first - 1 to `end_rate`
// at frame first + count and staying there to the clip's end (the result has
// the clip's frame count and uses fewer of its frames). Output frame
// first + k (k = -1 .. count) is the clip at time
//   first - 1 + (count + 1) (u - (1 - end_rate) (u^3 - u^4 / 2)),  u = (k + 1) / (count + 1)
// (the rate is 1 - (1 - end_rate) (3u^2 - 2u^3)), and each later frame is
// end_rate further on. Resampling in time keeps a planted foot where it is,
// so the copy slows with its real steps, never by sliding; it is the real
// motion slowed, not a real stop (the stride does not shorten). Root
// translations are interpolated linearly, rotations by slerp. Throws Error
// unless 1 <= count, first >= 1, first + count < FrameCount() and
// kMinStopRate <= end_rate <= 1.
Clip SlowToStop(const Clip& clip, int first, int count, float end_rate);

}  // namespace ainb::motion
