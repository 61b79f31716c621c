#include <random>

#include <gtest/gtest.h>

#include "motion/rotation.h"

using namespace ainb::motion;

namespace {
glm::quat RandomQuat(std::mt19937& rng) {
  std::normal_distribution<float> n;
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}
float QuatDistance(const glm::quat& a, const glm::quat& b) { return 1.0f - std::fabs(glm::dot(a, b)); }
}  // namespace

TEST(Rotation, AxisAngleRoundTrip) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const glm::quat q = RandomQuat(rng);
    EXPECT_LT(QuatDistance(q, QuatFromAxisAngle(AxisAngleFromQuat(q))), 1e-6f);
  }
  EXPECT_EQ(QuatFromAxisAngle(glm::vec3(0.0f)), glm::quat(1, 0, 0, 0));
  const glm::vec3 aa = AxisAngleFromQuat(glm::angleAxis(0.5f, glm::vec3(0, 1, 0)));
  EXPECT_NEAR(aa.y, 0.5f, 1e-6f);
}

TEST(Rotation, MatrixAnd6DRoundTrip) {
  std::mt19937 rng(2);
  for (int i = 0; i < 200; ++i) {
    const glm::quat q = RandomQuat(rng);
    EXPECT_LT(QuatDistance(q, QuatFromMat(MatFromQuat(q))), 1e-6f);
    EXPECT_LT(QuatDistance(q, QuatFromRot6D(Rot6DFromQuat(q))), 1e-6f);
  }
}

TEST(Rotation, Rot6DGramSchmidtAcceptsUnnormalisedInput) {
  const glm::quat q = glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, 3)));
  Rot6D r = Rot6DFromQuat(q);
  for (float& v : r.v) v *= 3.0f;
  r.v[3] += 0.5f * r.v[0];  // second column no longer orthogonal
  r.v[4] += 0.5f * r.v[1];
  r.v[5] += 0.5f * r.v[2];
  EXPECT_LT(QuatDistance(q, QuatFromRot6D(r)), 1e-5f);
}

TEST(Rotation, EulerRoundTripAllOrders) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-80.0f, 80.0f);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (int i = 0; i < 50; ++i) {
      const glm::vec3 e(u(rng) * 2.0f, u(rng), u(rng) * 2.0f);
      const glm::quat q = QuatFromEulerDeg(order, e);
      const glm::vec3 back = EulerDegFromQuat(q, order);
      EXPECT_LT(QuatDistance(q, QuatFromEulerDeg(order, back)), 1e-6f) << order;
      EXPECT_NEAR(back[1], e[1], 1e-2f) << order;
    }
  }
}

TEST(Rotation, EulerMatchesBvhConvention) {
  // BVH "Zrotation Xrotation Yrotation" = Rz * Rx * Ry applied to column vectors.
  const glm::quat q = QuatFromEulerDeg("ZXY", glm::vec3(90, 0, 0));
  const glm::vec3 v = q * glm::vec3(1, 0, 0);
  EXPECT_NEAR(v.y, 1.0f, 1e-6f);
}

TEST(Rotation, HeadingAndWrap) {
  EXPECT_NEAR(HeadingOfRotation(glm::quat(1, 0, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(HeadingOfRotation(QuatFromYaw(1.0f)), 1.0f, 1e-6f);
  EXPECT_NEAR(HeadingOfRotation(QuatFromYaw(-2.5f)), -2.5f, 1e-6f);
  // +90 deg yaw faces +X.
  const glm::vec3 f = QuatFromYaw(1.5707963f) * glm::vec3(0, 0, 1);
  EXPECT_NEAR(f.x, 1.0f, 1e-6f);
  EXPECT_NEAR(WrapAngle(3.5f), 3.5f - 6.2831853f, 1e-5f);
  EXPECT_NEAR(WrapAngle(-3.5f), -3.5f + 6.2831853f, 1e-5f);
  EXPECT_NEAR(WrapAngle(0.3f), 0.3f, 1e-6f);
}

TEST(Rotation, RotationBetweenAndSlerp) {
  const glm::vec3 a(1, 0, 0), b(0, 0, 1);
  EXPECT_LT(glm::length(RotationBetween(a, b) * a - b), 1e-6f);
  EXPECT_LT(glm::length(RotationBetween(a, -a) * a + a), 1e-5f);
  const glm::quat q0(1, 0, 0, 0), q1 = QuatFromYaw(1.0f);
  EXPECT_NEAR(HeadingOfRotation(Slerp(q0, q1, 0.25f)), 0.25f, 1e-5f);
  // Shortest arc: -q1 is the same rotation.
  EXPECT_NEAR(HeadingOfRotation(Slerp(q0, -q1, 0.5f)), 0.5f, 1e-5f);
}
