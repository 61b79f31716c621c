// Contact heights for clips recorded elsewhere. motion::ContactParams'
// height thresholds are the shared mocap's: its planted toes stand 4.2 cm
// and its planted ankles 11.7 cm above the floor, and the thresholds sit
// 1.8 and 2.3 cm above those. Another library's skeleton puts its foot
// joints elsewhere in the foot (or its floor elsewhere), so a real walk
// there can read as half skating. These estimate where a clip's own planted
// feet stand and move the thresholds with them. For measuring a clip
// (`ainb info`, the studio's overlays of a loaded clip); the evaluation keeps
// the fixed thresholds on the canonical skeleton (GMD's published ones).
#pragma once

#include "motion/clip.h"
#include "motion/contacts.h"
#include "motion/span.h"

namespace ainb::motion {

// Where the shared mocap's planted feet stand (the reference of
// ContactParams' defaults), metres above its floor.
inline constexpr float kReferencePlantedToeM = 0.042f;
inline constexpr float kReferencePlantedAnkleM = 0.117f;
// A clip whose planted heights are within this of the reference keeps the
// default thresholds unchanged (every shared clip is within 1.5 cm; the
// built-in walk's ankle stands 1.7 cm lower).
inline constexpr float kPlantedHeightToleranceM = 0.02f;

struct PlantedHeights {
  float toe_m = kReferencePlantedToeM;      // typical height of a planted toe
  float ankle_m = kReferencePlantedAnkleM;  // ... and ankle
};
// The 25th percentile over frames of the lower toe's (ankle's) height: in
// locomotion and standing one foot is planted most of the time, so the
// lower foot's low quartile is where a planted foot stands. positions:
// frame_count * 24 canonical joints; frame_count >= 1.
PlantedHeights EstimatePlantedHeights(Span<const glm::vec3> global_positions_m, int frame_count);

// `base` with its contact and skating heights moved by how far the clip's
// planted toe (ankle) stands from the reference, when either differs by more
// than kPlantedHeightToleranceM; `base` itself otherwise. Canonical skeleton
// (throws Error otherwise).
ContactParams ContactParamsForClip(const Clip& clip, const ContactParams& base = {});
ContactParams ContactParamsFor(const PlantedHeights& planted, const ContactParams& base = {});

}  // namespace ainb::motion
