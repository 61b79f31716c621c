// Where a generated target goes relative to the history: the one placement
// rule of the predictor (ml/predictor.cpp), the studio's placement arrow and
// its Ctrl+drag inverse. Pure geometry on the ground plane (y up, metres,
// yaw about +Y in radians, 0 = facing +Z, as motion/kinematics.h).
#pragma once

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
// The default distance: where a walk at the gait's speed gets in the
// transition's frames plus the one step from the last history frame to the
// target's first frame, turning at a constant rate by turn_deg on the way.
// That path is a circular arc of length L = speed * (frames + 1) / fps; its
// chord, L * sin(t / 2) / (t / 2) for a turn of t radians, lies along
// yaw + t / 2, the direction PlacementStart uses, so the start is the arc's
// end (a 180-degree turn: 2L / pi, not L). transition_frames comes from the
// transition model (never typed).
float DefaultPlacementDistanceM(Gait gait, int transition_frames, float turn_deg, float fps = 30.0f);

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
