#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/kinematics.h"

using namespace ainb::motion;

namespace {
// Positions for a clip whose only moving parts are the four foot joints.
std::vector<glm::vec3> FootTrack(int frames, const std::function<glm::vec3(int, int)>& foot) {
  std::vector<glm::vec3> p(static_cast<size_t>(frames) * 24, glm::vec3(0, 1, 0));
  for (int f = 0; f < frames; ++f)
    for (int s = 0; s < kFootSlotCount; ++s) p[f * 24 + FootSlotJoint(s)] = foot(f, s);
  return p;
}
}  // namespace

TEST(Contacts, PlantedFeetDoNotSlide) {
  const auto p = FootTrack(10, [](int, int s) { return glm::vec3(s * 0.1f, s % 2 ? 0.04f : 0.10f, 0.0f); });
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 10, 30.0f);
  EXPECT_EQ(a.stats.contact_frames_left, 10);
  EXPECT_EQ(a.stats.contact_frames_right, 10);
  EXPECT_FLOAT_EQ(a.stats.mean_sliding_cm_s, 0.0f);
  EXPECT_FLOAT_EQ(a.stats.skating_ratio, 0.0f);
}

TEST(Contacts, ContactRatioIsTheShareOfFootPairsDown) {
  // Ankles planted throughout, toes up (20 cm) in the second half of the
  // clip's 10 frame pairs (frames 6..10): 4 joints x 10 pairs, of which
  // 2 x 10 (ankles) + 2 x 5 (toes, pairs 1..5) are down.
  const auto p = FootTrack(11, [](int f, int s) { return glm::vec3(s * 0.1f, s % 2 ? (f <= 5 ? 0.04f : 0.20f) : 0.10f, 0.0f); });
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 11, 30.0f);
  EXPECT_FLOAT_EQ(a.stats.contact_ratio, 30.0f / 40.0f);
  // Over pairs 6..10 only the ankles are down.
  EXPECT_FLOAT_EQ(SlidingOverPairs(a, Span<const glm::vec3>(p), 11, 30.0f, 6, 10, false).contact_ratio, 0.5f);
}

TEST(Contacts, SlidingSpeedHandComputed) {
  // Every foot joint slides at 0.3 m/s (below the 1 m/s contact speed limit)
  // on the floor: sliding is 30 cm/s; toes below 5 cm but slower than
  // 0.5 m/s, so no GMD skating.
  const auto p = FootTrack(31, [](int f, int s) { return glm::vec3(f * 0.01f, s % 2 ? 0.04f : 0.10f, 0.0f); });
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 31, 30.0f);
  EXPECT_NEAR(a.stats.mean_sliding_cm_s, 30.0f, 1e-3f);
  EXPECT_NEAR(a.slide_m[5 * kFootSlotCount + kLeftToeSlot], 0.01f, 1e-6f);
  EXPECT_FLOAT_EQ(a.slide_m[0], 0.0f);
  EXPECT_FLOAT_EQ(a.stats.skating_ratio, 0.0f);
}

TEST(Contacts, GmdSkatingRatio) {
  // Toes at 3 cm moving 0.8 m/s during frames 0..10, then lifted to 20 cm.
  // Pairs 1..10 are low in both frames and fast; GMD's 5-pair running mean
  // (zeros outside the clip) at pair 1 is (0 + 0 + 3 x 0.8) / 5 = 0.48 m/s,
  // below 0.5, so pairs 2..10 skate: 9 of 20.
  const auto p = FootTrack(21, [](int f, int s) {
    const bool toe = s % 2;
    const float y = f <= 10 ? (toe ? 0.03f : 0.10f) : 0.2f;
    return glm::vec3(f * 0.8f / 30.0f, y, 0.0f);
  });
  ContactParams params;
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 21, 30.0f, params);
  EXPECT_NEAR(a.stats.skating_ratio, 9.0f / 20.0f, 1e-6f);
  EXPECT_EQ(a.skating[1], 0);
  EXPECT_EQ(a.skating[2], 1);
  EXPECT_EQ(a.skating[11], 0);  // frame 11 is lifted
  // Faster than the contact speed limit? 0.8 < 1.0 m/s: still contact.
  EXPECT_EQ(a.stats.contact_frames_left, 11);
  params.contact_speed_threshold_m_s = 0.5f;
  EXPECT_EQ(AnalyzeContacts(Span<const glm::vec3>(p), 21, 30.0f, params).stats.contact_frames_left, 0);
}

TEST(Contacts, GmdRunningMeanHandComputed) {
  // GMD's definition by hand on 8 frames (7 pairs) at 30 fps: the left toe
  // stays at 2 cm and moves per pair 0, 0, 3, 0, 0, 0, 0 cm (one flick of
  // 0.9 m/s); the right toe is lifted. Pair 3: speed 0.9 > 0.5 but its mean
  // over pairs 1..5 is 0.9 / 5 = 0.18: no skating (the instantaneous rule
  // alone would count 1 of 7). Then a steady 2 cm per pair (0.6 m/s) on pairs
  // 3..7 of a second clip: the means at pairs 3..7 are 0.36, 0.48, 0.6, 0.48,
  // 0.36, so only pair 5 skates: 1 of 7.
  const float step1[7] = {0, 0, 0.03f, 0, 0, 0, 0};
  const float step2[7] = {0, 0, 0.02f, 0.02f, 0.02f, 0.02f, 0.02f};
  for (int which = 0; which < 2; ++which) {
    const float* step = which ? step2 : step1;
    std::vector<float> x(8, 0.0f);
    for (int f = 1; f < 8; ++f) x[f] = x[f - 1] + step[f - 1];
    const auto p = FootTrack(8, [&](int f, int s) {
      return s == kLeftToeSlot ? glm::vec3(x[f], 0.02f, 0) : glm::vec3(0, 0.3f, 0);
    });
    const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 8, 30.0f);
    const int expected = which ? 1 : 0;
    int count = 0;
    for (int f = 1; f < 8; ++f) count += a.skating[f];
    EXPECT_EQ(count, expected) << "clip " << which;
    EXPECT_NEAR(a.stats.skating_ratio, expected / 7.0f, 1e-6f);
    if (which) {
      EXPECT_EQ(a.skating[5], 1);
    }
  }
}

TEST(Contacts, SeamPairsCountAPlantedFootsJump) {
  // A planted foot (toe at 3 cm, ankle at 10 cm, still) that jumps 30 cm
  // between frames 4 and 5: the contact rule (speed) drops the jump, so the
  // whole clip shows no sliding; counted as a seam pair it is 30 cm in 1/30 s.
  const auto p = FootTrack(10, [](int f, int s) { return glm::vec3(f >= 5 ? 0.3f : 0.0f, s % 2 ? 0.03f : 0.10f, 0.0f); });
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 10, 30.0f);
  EXPECT_FLOAT_EQ(SlidingOverPairs(a, Span<const glm::vec3>(p), 10, 30.0f, 5, 9, false).mean_sliding_cm_s, 0.0f);
  const SlidingStats seam = SlidingOverPairs(a, Span<const glm::vec3>(p), 10, 30.0f, 5, 9, true);
  // Pair 5 (a seam): 4 joints x 30 cm; pair 6 leaves frame 5, which the
  // speed rule holds out of contact; pairs 7, 8 and the seam pair 9 are still:
  // 16 contact pairs in all.
  EXPECT_NEAR(seam.mean_sliding_cm_s, 4 * 30.0 * 30.0 / 16.0, 1e-2);
  EXPECT_THROW(SlidingOverPairs(a, Span<const glm::vec3>(p), 10, 30.0f, 0, 9, true), Error);
}

TEST(Contacts, SeamJumpOfAHardCutAndOfASmoothClip) {
  // Root and feet move at a constant 1 m/s along X: no jump anywhere.
  std::vector<glm::vec3> smooth(12 * 24), cut(12 * 24);
  for (int f = 0; f < 12; ++f)
    for (int j = 0; j < 24; ++j) {
      smooth[f * 24 + j] = glm::vec3(f / 30.0f, 0.5f, 0.0f);
      cut[f * 24 + j] = glm::vec3(f / 30.0f + (f >= 6 ? 0.5f : 0.0f), 0.5f, 0.0f);  // 50 cm jump at 6
    }
  const SeamJump s = MeasureSeam(Span<const glm::vec3>(smooth), 12, 30.0f, 6);
  EXPECT_NEAR(s.pos_cm, 0.0, 1e-4);
  EXPECT_NEAR(s.vel_cm_s, 0.0, 1e-2);
  const SeamJump c = MeasureSeam(Span<const glm::vec3>(cut), 12, 30.0f, 6);
  EXPECT_NEAR(c.pos_cm, 50.0, 1e-3);
  EXPECT_NEAR(c.vel_cm_s, 0.0, 1e-2);  // same velocity after the cut
  // A stop at the join: moving 1 m/s, then still from frame 6 on.
  std::vector<glm::vec3> stop(12 * 24);
  for (int f = 0; f < 12; ++f)
    for (int j = 0; j < 24; ++j) stop[f * 24 + j] = glm::vec3(std::min(f, 5) / 30.0f, 0.5f, 0.0f);
  const SeamJump st = MeasureSeam(Span<const glm::vec3>(stop), 12, 30.0f, 6);
  EXPECT_NEAR(st.pos_cm, 100.0 / 30.0, 1e-3);
  EXPECT_NEAR(st.vel_cm_s, 100.0, 1e-2);
  EXPECT_THROW(MeasureSeam(Span<const glm::vec3>(stop), 12, 30.0f, 1), Error);
  EXPECT_THROW(MeasureSeam(Span<const glm::vec3>(stop), 12, 30.0f, 11), Error);
}

TEST(Contacts, BuiltinWalkHasAlternatingContacts) {
  const ContactAnalysis a = AnalyzeContacts(MakeBuiltinWalk());
  EXPECT_GT(a.stats.contact_frames_left, 60);
  EXPECT_GT(a.stats.contact_frames_right, 60);
  EXPECT_LT(a.stats.mean_sliding_cm_s, 8.0f);
}

TEST(Contacts, JobValidatesSizes) {
  std::vector<glm::vec3> p(24 * 3);
  std::vector<uint8_t> c(12);
  std::vector<float> s(11);
  FootContactJob job;
  job.frame_count = 3;
  job.global_positions_m = p;
  job.contact = c;
  job.slide_m = s;
  EXPECT_FALSE(job.Run());
  s.resize(12);
  job.slide_m = s;
  EXPECT_TRUE(job.Run());
}
