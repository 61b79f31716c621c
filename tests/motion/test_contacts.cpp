#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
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
  const auto p = FootTrack(21, [](int f, int s) {
    const bool toe = s % 2;
    const float y = f <= 10 ? (toe ? 0.03f : 0.10f) : 0.2f;
    return glm::vec3(f * 0.8f / 30.0f, y, 0.0f);
  });
  ContactParams params;
  const ContactAnalysis a = AnalyzeContacts(Span<const glm::vec3>(p), 21, 30.0f, params);
  EXPECT_NEAR(a.stats.skating_ratio, 10.0f / 20.0f, 1e-6f);
  // Faster than the contact speed limit? 0.8 < 1.0 m/s: still contact.
  EXPECT_EQ(a.stats.contact_frames_left, 11);
  params.contact_speed_threshold_m_s = 0.5f;
  EXPECT_EQ(AnalyzeContacts(Span<const glm::vec3>(p), 21, 30.0f, params).stats.contact_frames_left, 0);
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
