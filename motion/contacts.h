// Foot contacts and foot sliding on the canonical skeleton.
#pragma once

#include <cstdint>
#include <vector>

#include "motion/clip.h"
#include "motion/span.h"

namespace ainb::motion {

// The four foot joints contacts are measured on, in this order.
enum FootJointSlot : int { kLeftAnkleSlot = 0, kLeftToeSlot, kRightAnkleSlot, kRightToeSlot, kFootSlotCount };
// Canonical joint index of each slot (left_ankle, left_foot, right_ankle,
// right_foot).
int FootSlotJoint(int slot);

// Thresholds of the contact and sliding measures. Heights are above the
// floor plane y = floor_height_m.
struct ContactParams {
  // An ankle is in contact below this height, metres. On the shared mocap a
  // planted ankle stands 11-13 cm above the floor (median 11.7 cm).
  float ankle_height_threshold_m = 0.14f;
  // A toe (SMPL "foot" joint, the ball of the foot) is in contact below this
  // height, metres (planted: 4-5 cm on the shared mocap).
  float toe_height_threshold_m = 0.06f;
  // ... and a joint is in contact only while its horizontal speed is below
  // this, m/s (central difference over neighbouring frames).
  float contact_speed_threshold_m_s = 1.0f;
  // Height of the floor, metres.
  float floor_height_m = 0.0f;
  // GMD's skating ratio: a frame pair skates when a toe joint is below
  // skate_height_threshold_m in both frames and moves faster than
  // skate_speed_threshold_m_s horizontally between them.
  float skate_height_threshold_m = 0.05f;
  float skate_speed_threshold_m_s = 0.5f;
};

// Per-frame contact and slide of the four foot joints. Allocates nothing.
struct FootContactJob {
  ContactParams params;
  float fps = 30.0f;                        // > 0
  int frame_count = 0;                      // >= 1
  Span<const glm::vec3> global_positions_m; // frame_count * 24, canonical order
  Span<uint8_t> contact;                    // out: frame_count * 4 (0/1), slot order
  // out: horizontal displacement (m) of each slot from the previous frame
  // while in contact in both frames, else 0; frame 0 is 0. frame_count * 4.
  Span<float> slide_m;

  bool Validate() const;
  bool Run() const;
};

// Summary of a clip's contacts and sliding.
struct SlidingStats {
  int contact_frames_left = 0;   // frames where the left ankle or toe is in contact
  int contact_frames_right = 0;
  // Mean horizontal speed of foot joints while in contact (over all in-contact
  // frame pairs of all four joints), cm/s. 0 when there is no contact.
  float mean_sliding_cm_s = 0.0f;
  // Fraction of frame pairs in which either toe skates (GMD), in [0, 1].
  float skating_ratio = 0.0f;
};

// Contact flags, per-frame slide and the summary for a clip on the canonical
// skeleton (throws Error on another skeleton).
struct ContactAnalysis {
  std::vector<uint8_t> contact;   // frames * 4
  std::vector<float> slide_m;     // frames * 4
  SlidingStats stats;
};
ContactAnalysis AnalyzeContacts(const Clip& clip, const ContactParams& params = {});
// Same, from precomputed global positions (frames * 24).
ContactAnalysis AnalyzeContacts(Span<const glm::vec3> global_positions_m, int frame_count, float fps,
                                const ContactParams& params = {});

}  // namespace ainb::motion
