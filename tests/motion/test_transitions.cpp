#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/rotation.h"
#include "motion/transitions.h"

using namespace ainb::motion;

namespace {
// The built-in walk's first 60 frames as history, frames 100.. as target.
struct Pair {
  Clip walk = MakeBuiltinWalk();
  Clip before = walk.Slice(0, 60);
  Clip after = walk.Slice(100, 40);
};
float AngleDeg(const glm::quat& a, const glm::quat& b) {
  return glm::length(AxisAngleFromQuat(glm::normalize(a * glm::inverse(b)))) * 57.29578f;
}
}  // namespace

TEST(Transitions, InterpolationIsLerpAndSlerp) {
  const Pair p;
  const Clip t = MakeTransition(TransitionMethod::kInterpolation, p.before, p.after, 39);
  ASSERT_EQ(t.FrameCount(), 39);
  // Frame 19 is the midpoint (u = 20/40).
  const glm::vec3 mid = 0.5f * (p.before.RootTranslation(59) + p.after.RootTranslation(0));
  EXPECT_NEAR(glm::length(t.RootTranslation(19) - mid), 0.0f, 1e-5f);
  for (int j = 0; j < t.JointCount(); ++j)
    EXPECT_LT(AngleDeg(t.Rotation(19, j), Slerp(p.before.Rotation(59, j), p.after.Rotation(0, j), 0.5f)), 0.01f) << j;
}

TEST(Transitions, InertializeOffsetHandComputed) {
  // No initial velocity, blend 1 s: Bollo's a0 = -20 x0 and
  // x(t) = x0 (1 - 10 t^2 + 20 t^3 - 15 t^4 + 4 t^5), so x(0.5) = 0.1875 x0.
  EXPECT_NEAR(InertializeOffset(2.0f, 0.0f, 1.0f, 0.5f), 0.375f, 1e-5f);
  // Zero velocity at the end of the blend.
  EXPECT_NEAR((InertializeOffset(2.0f, 0.0f, 1.0f, 0.999f) - InertializeOffset(2.0f, 0.0f, 1.0f, 0.998f)) / 1e-3f, 0.0f, 1e-3f);
  EXPECT_NEAR(InertializeOffset(2.0f, 0.0f, 1.0f, 0.0f), 2.0f, 1e-6f);
  EXPECT_FLOAT_EQ(InertializeOffset(2.0f, 0.0f, 1.0f, 1.0f), 0.0f);
  // Moving towards zero at v0: the initial slope is v0.
  const float h = 1e-3f;
  EXPECT_NEAR((InertializeOffset(1.0f, -1.5f, 1.0f, h) - 1.0f) / h, -1.5f, 0.02f);
  // Moving away is clamped (no overshoot): same as zero velocity.
  EXPECT_FLOAT_EQ(InertializeOffset(1.0f, 3.0f, 1.0f, 0.3f), InertializeOffset(1.0f, 0.0f, 1.0f, 0.3f));
  // Sign symmetric, monotone, never past zero.
  EXPECT_FLOAT_EQ(InertializeOffset(-1.0f, 1.5f, 1.0f, 0.4f), -InertializeOffset(1.0f, -1.5f, 1.0f, 0.4f));
  float prev = 1.0f;
  for (float t = 0.0f; t <= 1.0f; t += 0.05f) {
    const float x = InertializeOffset(1.0f, -1.0f, 1.0f, t);
    EXPECT_LE(x, prev + 1e-6f);
    EXPECT_GE(x, -1e-6f);
    prev = x;
  }
}

TEST(Transitions, InertializationContinuesTheHistoryAndLandsOnTheTarget) {
  const Pair p;
  const int T = 40;
  const Clip t = MakeTransition(TransitionMethod::kInertialization, p.before, p.after, T);
  // First frame: one step on at the history's velocity, within 2.5 cm (the
  // quintic's initial deceleration, and the velocity across the offset's
  // direction is dropped, as Bollo's vector form does).
  const glm::vec3 step = p.before.RootTranslation(59) - p.before.RootTranslation(58);
  const glm::vec3 want = p.before.RootTranslation(59) + step;
  const glm::vec3 d = t.RootTranslation(0) - want;
  EXPECT_LT(glm::length(glm::vec2(d.x, d.z)), 0.025f);
  // Last frame: close to the target's first pose.
  EXPECT_LT(glm::length(t.RootTranslation(T - 1) - p.after.RootTranslation(0)), 0.01f);
  for (int j = 0; j < t.JointCount(); ++j) EXPECT_LT(AngleDeg(t.Rotation(T - 1, j), p.after.Rotation(0, j)), 1.0f) << j;
}

TEST(Transitions, HoldAndHardCutCopyOnePose) {
  const Pair p;
  const Clip hold = MakeTransition(TransitionMethod::kHold, p.before, p.after, 10);
  const Clip cut = MakeTransition(TransitionMethod::kHardCut, p.before, p.after, 10);
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(hold.RootTranslation(k), p.before.RootTranslation(59));
    EXPECT_EQ(cut.RootTranslation(k), p.after.RootTranslation(0));
  }
}

TEST(Transitions, ValidationAndNames) {
  const Pair p;
  EXPECT_THROW(MakeTransition(TransitionMethod::kInterpolation, p.before, p.after, 0), Error);
  EXPECT_THROW(MakeTransition(TransitionMethod::kInterpolation, p.before.Slice(0, 1), p.after, 5), Error);
  for (const char* n : {"interp", "inertialization", "hard_cut", "hold"})
    EXPECT_STREQ(TransitionMethodName(ParseTransitionMethod(n)), n);
  try {
    ParseTransitionMethod("cubic");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inertialization"), std::string::npos);
  }
}

TEST(Transitions, ConcatKeepsFramesInOrder) {
  const Pair p;
  const Clip c = ConcatClips({&p.before, &p.after});
  ASSERT_EQ(c.FrameCount(), 100);
  EXPECT_EQ(c.RootTranslation(60), p.after.RootTranslation(0));
  EXPECT_THROW(ConcatClips({}), Error);
}
