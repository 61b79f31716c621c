// Left-right mirroring of motion on the canonical skeleton: the reflection
// x -> -x (the character's left is +X) with left and right joints swapped,
// so a walk turning left becomes the same walk turning right. Training data
// augmentation for the generative models (docs/data.md).
#pragma once

#include <string>

#include "motion/clip.h"
#include "motion/dataset.h"

namespace ainb::motion {

// The canonical joint that `joint` becomes under mirroring (left_hip <->
// right_hip, ...; spine, neck, head and pelvis map to themselves).
int CanonicalMirrorJoint(int joint);

// A rotation reflected through the plane x = 0: (w, x, y, z) -> (w, x, -y, -z).
glm::quat MirrorRotation(const glm::quat& q);

// The clip mirrored: skeleton offsets, root translation and every local
// rotation reflected, left and right joints swapped. Mirroring twice gives the
// input back (up to float rounding). Throws Error unless the clip has the
// canonical topology.
Clip MirrorClip(const Clip& clip);

// A content label under mirroring: "left" and "right" swapped as words
// ("walk-turn-left" -> "walk-turn-right"); other labels unchanged.
std::string MirrorContent(const std::string& content);

// Suffix of a mirrored clip's path ("<file>#mirrored"), so a mirrored copy
// never shares a path with its source.
inline constexpr const char* kMirroredPathSuffix = "#mirrored";

// Appends a mirrored copy of every clip of `split` (content mirrored, gait,
// style, dataset and split kept; path + kMirroredPathSuffix). Returns how
// many were added.
int AppendMirroredClips(Dataset& d, Split split);

}  // namespace ainb::motion
