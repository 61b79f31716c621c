// Pivot-turn warping: training data that turns further than the mocap does.
//
// The shared mocap's in-betweening windows rarely turn more than 74 degrees
// (95th percentile), while prediction imposes turns up to 180. WarpTurn adds
// a heading change to a real clip the way people turn on the spot: each
// frame of a range turns the whole body by a share of the turn about the
// foot that is planted in that frame, so the planted foot keeps its place
// and the swing leg carries the turn to the next step. Only the root moves
// (its translation and rotation); no local joint rotation changes, so no
// bone length and no pose does.
#pragma once

#include <vector>

#include "motion/clip.h"
#include "motion/contacts.h"

namespace ainb::motion {

// The share of a frame's turn, by what is planted (the contact rule's flags
// of the input clip at that frame): one foot with one joint down turns about
// that joint (the foot stays exactly); one foot flat (ankle and toe down)
// turns about their midpoint at a quarter share, since both joints then
// sweep a little; no foot down (a run's flight) turns about the root at a
// full share; both feet down do not turn (either would slide). The quarter:
// on 300 train-split gait windows turned 90-180 degrees over 40 frames the
// warped frames slide 11.3 cm/s (the input 8.4; turned about the root, 19.0);
// a full share slides 12.9, a tenth 10.6 but spins the body the faster on
// its heel or toe alone (tests/motion/test_turn_warp.cpp prints the figures).
constexpr float kTurnWarpFlatFootShare = 0.25f;

struct TurnWarpResult {
  bool warped = false;  // false: no frame of the range could turn (both feet down throughout); clip unchanged
  Clip clip;            // the warped clip (the input when !warped)
  // Per frame of the clip: the heading added (radians, in RootHeadingRad's
  // sense), 0 before the range and turn_rad from its end on.
  std::vector<float> added_heading_rad;
};

// Adds `turn_rad` (finite, |turn_rad| <= pi) of heading over frames
// [first, first + count) of a clip on the canonical skeleton (throws Error
// otherwise, or on a bad range). Each frame's share is the planted-foot share
// above times a half-sine envelope over the range (0 at its ends), so the
// turn rate starts and ends smoothly at the real frames around it. Frames
// before `first` are unchanged; frames from first + count on are moved
// rigidly (their own motion kept) by the whole turn about where the range
// left them.
TurnWarpResult WarpTurn(const Clip& clip, int first, int count, float turn_rad, const ContactParams& params = {});

}  // namespace ainb::motion
