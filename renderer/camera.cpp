#include "renderer/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace ainb::renderer {

glm::vec3 Camera::Eye() const {
  const float c = std::cos(pitch_rad);
  return target + distance_m * glm::vec3(c * std::sin(yaw_rad), std::sin(pitch_rad), c * std::cos(yaw_rad));
}

glm::mat4 Camera::View() const { return glm::lookAt(Eye(), target, glm::vec3(0, 1, 0)); }

glm::mat4 Camera::Projection(float aspect) const { return glm::perspective(fov_y_rad, aspect, near_m, far_m); }

void Camera::Orbit(float dyaw, float dpitch) {
  yaw_rad += dyaw;
  pitch_rad = std::clamp(pitch_rad + dpitch, -1.5f, 1.5f);
}

void Camera::Pan(float right, float up) {
  const glm::vec3 fwd = glm::normalize(target - Eye());
  const glm::vec3 r = glm::normalize(glm::cross(fwd, glm::vec3(0, 1, 0)));
  const glm::vec3 u = glm::cross(r, fwd);
  target += (r * right + u * up) * distance_m;
}

void Camera::Zoom(float factor) { distance_m = std::clamp(distance_m / std::max(factor, 1e-3f), 0.2f, 150.0f); }

void Camera::Frame(const glm::vec3& lo, const glm::vec3& hi, float aspect) {
  target = (lo + hi) * 0.5f;
  const float radius = std::max(glm::length(hi - lo) * 0.5f, 0.3f);
  const float half_fov = 0.5f * std::min(fov_y_rad, 2.0f * std::atan(std::tan(fov_y_rad * 0.5f) * aspect));
  distance_m = radius / std::sin(half_fov) * 1.02f;
}

glm::vec3 ProjectToPixels(const Camera& cam, const glm::vec3& world, int width, int height) {
  const glm::vec4 clip = cam.ViewProjection(static_cast<float>(width) / height) * glm::vec4(world, 1.0f);
  if (clip.w <= 0.0f) return glm::vec3(-1.0f, -1.0f, -1.0f);
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return glm::vec3((ndc.x * 0.5f + 0.5f) * width, (1.0f - (ndc.y * 0.5f + 0.5f)) * height, ndc.z);
}

}  // namespace ainb::renderer
