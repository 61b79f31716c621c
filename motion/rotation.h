// Rotation conversions among unit quaternions, 3x3 matrices, axis-angle
// vectors and the continuous 6D representation (Zhou et al. 2019).
// All angles are radians unless a name says _deg. Quaternions are glm::quat
// (w, x, y, z); matrices are column-major glm::mat3 acting on column vectors.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace ainb::motion {

// Axis-angle vector (axis * angle_rad) -> unit quaternion. Zero vector gives
// identity.
glm::quat QuatFromAxisAngle(const glm::vec3& axis_angle);
// Unit quaternion -> axis-angle vector with angle in [0, pi].
glm::vec3 AxisAngleFromQuat(const glm::quat& q);

// Rotation matrix <-> unit quaternion (w >= 0 not guaranteed for the result).
glm::mat3 MatFromQuat(const glm::quat& q);
glm::quat QuatFromMat(const glm::mat3& m);

// 6D representation: the first two columns of the rotation matrix, stored as
// [c0.x, c0.y, c0.z, c1.x, c1.y, c1.z].
struct Rot6D {
  float v[6];
};
Rot6D Rot6DFromQuat(const glm::quat& q);
// Gram-Schmidt back to a rotation; any non-degenerate 6 numbers are accepted.
glm::quat QuatFromRot6D(const Rot6D& r);

// Euler angles in degrees applied in the given order of axis letters, e.g.
// "ZXY" means R = Rz * Rx * Ry (intrinsic, as BVH channels list them).
glm::quat QuatFromEulerDeg(const char order[3], const glm::vec3& angles_deg_in_order);
// Inverse of QuatFromEulerDeg for the same order (angles in degrees, listed
// in the order's axis sequence).
glm::vec3 EulerDegFromQuat(const glm::quat& q, const char order[3]);

// Yaw (rotation about +Y) of the direction a rotation maps +Z to, in
// radians in (-pi, pi]; 0 means facing +Z, +pi/2 means facing +X.
float HeadingOfRotation(const glm::quat& q);
// Rotation about +Y by yaw_rad.
glm::quat QuatFromYaw(float yaw_rad);
// Wraps an angle to (-pi, pi].
float WrapAngle(float angle_rad);

// Shortest rotation taking unit vector from to unit vector to.
glm::quat RotationBetween(const glm::vec3& from, const glm::vec3& to);

// Spherical interpolation along the shortest arc; t in [0, 1].
glm::quat Slerp(const glm::quat& a, const glm::quat& b, float t);

}  // namespace ainb::motion
