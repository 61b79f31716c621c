// Where a generated target goes relative to the history: the one placement
// rule of the predictor (ml/predictor.cpp), the studio's placement arrow and
// its Ctrl+drag inverse. Pure geometry on the ground plane (y up, metres,
// yaw about +Y in radians, 0 = facing +Z, as motion/kinematics.h).
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

#include "motion/clip.h"
#include "motion/dataset.h"

namespace ainb::motion {

// A target's placement, relative to the last history frame: its heading
// changes by turn_deg (+ = left, -180..180) and its first root lies
// distance_m (>= 0) away along the mean of the two headings (yaw + turn / 2),
// so a turning path arcs.
struct TargetPlacement {
  float turn_deg = 0.0f;
  float distance_m = 0.0f;
};

// Typical ground speed of a gait (m/s), measured on the shared mocap's gait
// clips: Walk 1.2, Jog 2.4, Run 3.6, Step 0.6.
float GaitSpeedMS(Gait gait);
// Ground speeds at a transition's two ends (m/s, >= 0): the history's over
// its last frames and the target's over its first (motion::MeanRootSpeedMS
// over kPlacementSpeedPairs frame pairs: the transition model's context). NaN =
// not known (before the target exists): the gait's speed.
struct PlacementSpeeds {
  float history_m_s = NAN;
  float target_m_s = NAN;
};
// Frame pairs the end speeds average at each end of a transition.
constexpr int kPlacementSpeedPairs = 5;
// The ground speed at frame `last` of a history, over its last
// kPlacementSpeedPairs frame pairs, or as many as there are from `first` on.
float HistoryEndSpeedMS(const Clip& history, int last, int first = 0);
// The ends' speeds of a transition from frame `last` of `history` into
// `target` (its frame 0 on), each over up to kPlacementSpeedPairs pairs.
PlacementSpeeds TransitionEndSpeeds(const Clip& history, int last, const Clip& target);

// The default distance: where a body gets in the transition's frames plus
// the one step from the last history frame to the target's first frame,
// its speed changing steadily from the history's to the target's, turning
// at a constant rate by turn_deg on the way. The mean speed is
// (v_history + v_target) / 2, and at least a third of the gait's typical
// speed (GaitSpeedMS: from still to still, the body still gets somewhere in
// the gait asked for); an end not known yet (NaN) moves at the gait's speed.
// The path is a circular arc of length L = that mean * (frames + 1) / fps,
// and its chord, L * sin(t / 2) / (t / 2) for a turn of t radians, lies
// along yaw + t / 2, the direction PlacementStart uses, so the start is the
// arc's end (a 180-degree turn: 2L / pi, not L). The ramp fits the shared
// mocap: on the train split's T40 windows the real distance over it has a
// median of 0.96 where the body slows to below half its speed (79 windows),
// 1.01 elsewhere, where the earlier rule, the Bezier profile through the
// gait's speed (mean (v_history + v_gait + v_target) / 3), gave 0.83 and
// 0.96 (tests/motion/test_placement.cpp prints them); chosen over it on the
// validation split (README, "Default placement"). transition_frames comes
// from the transition model (never typed).
float DefaultPlacementDistanceM(Gait gait, int transition_frames, float turn_deg, PlacementSpeeds ends = {},
                                float fps = 30.0f);

// Where the target's first root goes (on the ground, y = 0) and its heading.
struct PlacedStart {
  glm::vec3 position{0.0f};
  float heading_rad = 0.0f;
};
PlacedStart PlacementStart(const glm::vec3& history_root, float history_yaw_rad, const TargetPlacement& placement);
// The inverse: the placement whose start is `ground_point` (its y ignored),
// turn clamped to -180..180 degrees.
TargetPlacement PlacementThrough(const glm::vec3& history_root, float history_yaw_rad, const glm::vec3& ground_point);
// The placement relative to a clip's frame `last_history_frame` (its root
// and heading).
PlacedStart PlacementStartAfter(const Clip& history, int last_history_frame, const TargetPlacement& placement);

// `target` moved rigidly so that its frame 0, canonicalised (root at the
// origin, facing +Z), starts where PlacementStart says. Only the root's
// rotation and translation change; every other joint's rotation is kept bit
// for bit.
Clip PlaceTarget(const Clip& target, const PlacedStart& start);

}  // namespace ainb::motion
