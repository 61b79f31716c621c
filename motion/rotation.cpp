#include "motion/rotation.h"

#include <cmath>

namespace ainb::motion {
namespace {
constexpr float kPi = 3.14159265358979323846f;

int AxisIndex(char c) {
  switch (c) {
    case 'X': case 'x': return 0;
    case 'Y': case 'y': return 1;
    default: return 2;
  }
}

glm::quat AxisRotation(int axis, float angle_rad) {
  glm::vec3 a(0.0f);
  a[axis] = 1.0f;
  return glm::angleAxis(angle_rad, a);
}

// Row r, column c of a column-major glm matrix.
float At(const glm::mat3& m, int r, int c) { return m[c][r]; }
}  // namespace

glm::quat QuatFromAxisAngle(const glm::vec3& axis_angle) {
  const float angle = glm::length(axis_angle);
  if (angle < 1e-12f) return glm::quat(1, 0, 0, 0);
  return glm::angleAxis(angle, axis_angle / angle);
}

glm::vec3 AxisAngleFromQuat(const glm::quat& q_in) {
  glm::quat q = glm::normalize(q_in);
  if (q.w < 0) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = glm::length(v);
  if (s < 1e-12f) return glm::vec3(0.0f);
  const float angle = 2.0f * std::atan2(s, q.w);
  return v / s * angle;
}

glm::mat3 MatFromQuat(const glm::quat& q) { return glm::mat3_cast(glm::normalize(q)); }

glm::quat QuatFromMat(const glm::mat3& m) { return glm::normalize(glm::quat_cast(m)); }

Rot6D Rot6DFromQuat(const glm::quat& q) {
  const glm::mat3 m = MatFromQuat(q);
  return Rot6D{{m[0].x, m[0].y, m[0].z, m[1].x, m[1].y, m[1].z}};
}

glm::quat QuatFromRot6D(const Rot6D& r) {
  glm::vec3 a(r.v[0], r.v[1], r.v[2]);
  glm::vec3 b(r.v[3], r.v[4], r.v[5]);
  const float la = glm::length(a);
  glm::vec3 c0 = la > 1e-12f ? a / la : glm::vec3(1, 0, 0);
  glm::vec3 b_orth = b - glm::dot(c0, b) * c0;
  float lb = glm::length(b_orth);
  glm::vec3 c1;
  if (lb > 1e-12f) {
    c1 = b_orth / lb;
  } else {  // degenerate: pick any perpendicular
    c1 = std::fabs(c0.x) < 0.9f ? glm::normalize(glm::cross(c0, glm::vec3(1, 0, 0)))
                                : glm::normalize(glm::cross(c0, glm::vec3(0, 1, 0)));
  }
  const glm::vec3 c2 = glm::cross(c0, c1);
  return QuatFromMat(glm::mat3(c0, c1, c2));
}

glm::quat QuatFromEulerDeg(const char order[3], const glm::vec3& angles_deg) {
  const float k = kPi / 180.0f;
  return AxisRotation(AxisIndex(order[0]), angles_deg[0] * k) *
         AxisRotation(AxisIndex(order[1]), angles_deg[1] * k) *
         AxisRotation(AxisIndex(order[2]), angles_deg[2] * k);
}

glm::vec3 EulerDegFromQuat(const glm::quat& q, const char order[3]) {
  const int i = AxisIndex(order[0]), j = AxisIndex(order[1]), k = AxisIndex(order[2]);
  // Even permutations of (0,1,2) have (j - i) mod 3 == 1.
  const float s = ((j - i + 3) % 3 == 1) ? 1.0f : -1.0f;
  const glm::mat3 m = MatFromQuat(q);
  const float sb = glm::clamp(s * At(m, i, k), -1.0f, 1.0f);
  float a, b, c;
  b = std::asin(sb);
  if (std::fabs(sb) < 0.9999f) {
    a = std::atan2(-s * At(m, j, k), At(m, k, k));
    c = std::atan2(-s * At(m, i, j), At(m, i, i));
  } else {  // gimbal lock: put everything in the first angle
    c = 0.0f;
    a = std::atan2(s * At(m, k, j), At(m, j, j));
  }
  const float d = 180.0f / kPi;
  return glm::vec3(a * d, b * d, c * d);
}

float WrapAngle(float angle_rad) {
  float a = std::fmod(angle_rad + kPi, 2.0f * kPi);
  if (a <= 0.0f) a += 2.0f * kPi;
  return a - kPi;
}

float HeadingOfRotation(const glm::quat& q) {
  const glm::vec3 f = q * glm::vec3(0, 0, 1);
  if (f.x * f.x + f.z * f.z < 1e-12f) return 0.0f;
  return std::atan2(f.x, f.z);
}

glm::quat QuatFromYaw(float yaw_rad) { return glm::angleAxis(yaw_rad, glm::vec3(0, 1, 0)); }

glm::quat RotationBetween(const glm::vec3& from, const glm::vec3& to) {
  const glm::vec3 f = glm::normalize(from), t = glm::normalize(to);
  const float d = glm::dot(f, t);
  if (d > 1.0f - 1e-7f) return glm::quat(1, 0, 0, 0);
  if (d < -1.0f + 1e-7f) {
    glm::vec3 axis = glm::cross(glm::vec3(1, 0, 0), f);
    if (glm::dot(axis, axis) < 1e-8f) axis = glm::cross(glm::vec3(0, 1, 0), f);
    return glm::angleAxis(kPi, glm::normalize(axis));
  }
  const glm::vec3 c = glm::cross(f, t);
  return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

glm::quat Slerp(const glm::quat& a, const glm::quat& b_in, float t) {
  glm::quat b = b_in;
  float cos_theta = glm::dot(a, b);
  if (cos_theta < 0.0f) {  // take the short way round
    b = -b;
    cos_theta = -cos_theta;
  }
  if (cos_theta > 0.9995f) return glm::normalize(a * (1.0f - t) + b * t);
  const float theta = std::acos(cos_theta);
  const float s = std::sin(theta);
  return glm::normalize(a * (std::sin((1.0f - t) * theta) / s) + b * (std::sin(t * theta) / s));
}

}  // namespace ainb::motion
