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
// The horizontal speed (m/s) of foot slot `slot` at frame `frame` that the
// contact rule compares with its speed limit: the central difference over
// the neighbouring frames (one-sided at the clip's ends, 0 for one frame).
// global_positions_m: frame_count * 24, canonical order.
float FootSpeedMS(Span<const glm::vec3> global_positions_m, int frame_count, float fps, int frame, int slot);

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
  // GMD's skating ratio (Karunratanakul et al. 2023, calculate_skating_ratio
  // in guided-motion-diffusion's metrics), exactly: a frame pair (f-1, f)
  // skates when a toe joint is below skate_height_threshold_m in both frames
  // and both its horizontal speed over the pair and the running mean of that
  // speed over skate_average_pairs pairs centred on it (pairs outside the clip
  // count as 0, scipy's uniform_filter1d mode='constant') exceed
  // skate_speed_threshold_m_s. GMD measures at 20 fps (HumanML3D); we at the
  // clip's rate (30 fps), so its 5-pair mean spans 0.17 s here, 0.25 s there.
  float skate_height_threshold_m = 0.05f;
  float skate_speed_threshold_m_s = 0.5f;
  int skate_average_pairs = 5;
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
  // Fraction of the four foot joints' frame pairs in contact (the pairs
  // mean_sliding_cm_s is over), in [0, 1]: how much of the time feet are
  // down at all (a cleanup that lifts feet off the floor lowers it).
  float contact_ratio = 0.0f;
};

// Contact flags, per-frame slide and the summary for a clip on the canonical
// skeleton (throws Error on another skeleton).
struct ContactAnalysis {
  std::vector<uint8_t> contact;   // frames * 4
  std::vector<float> slide_m;     // frames * 4
  // Per frame f: 1 when the pair (f-1, f) skates (GMD, either toe); [0] = 0.
  std::vector<uint8_t> skating;   // frames
  SlidingStats stats;             // over every frame pair of the clip
};
ContactAnalysis AnalyzeContacts(const Clip& clip, const ContactParams& params = {});
// Same, from precomputed global positions (frames * 24).
ContactAnalysis AnalyzeContacts(Span<const glm::vec3> global_positions_m, int frame_count, float fps,
                                const ContactParams& params = {});

// Sliding and skating of the frame pairs (f-1, f) for f in [first, last] of
// an analysed clip whose other frames are context (they only feed the
// contact speed and GMD's running mean). With `seams`, the pairs f = first
// and f = last are joins: there a joint is in contact when it is below its
// height threshold in both frames, whatever its speed, so the jump of a
// planted foot across a join counts as sliding. 1 <= first <= last < frames.
SlidingStats SlidingOverPairs(const ContactAnalysis& analysis, Span<const glm::vec3> global_positions_m, int frame_count,
                              float fps, int first, int last, bool seams, const ContactParams& params = {});

// The jump at a join between frames k-1 and k (k >= 2, k + 1 < frames), for
// the root and the four foot joints: the position deviation of frame k from
// the constant-velocity continuation 2 p[k-1] - p[k-2], and the velocity
// deviation of the first velocity after the join, (p[k+1] - p[k]) * fps,
// from the last one before it, (p[k-1] - p[k-2]) * fps. Means over the five
// joints, in cm and cm/s.
struct SeamJump {
  double pos_cm = 0.0;
  double vel_cm_s = 0.0;
};
SeamJump MeasureSeam(Span<const glm::vec3> global_positions_m, int frame_count, float fps, int k);

}  // namespace ainb::motion
