// Orbit camera: yaw/pitch/distance around a target, perspective projection.
#pragma once

#include <glm/glm.hpp>

namespace ainb::renderer {

struct Camera {
  glm::vec3 target{0.0f, 0.9f, 0.0f};  // orbit centre, metres
  float yaw_rad = 0.6f;                // about +Y; 0 looks from +Z towards -Z
  float pitch_rad = 0.25f;             // elevation above the horizon, (-1.5, 1.5)
  float distance_m = 4.0f;             // > 0
  float fov_y_rad = 0.7f;
  float near_m = 0.05f, far_m = 200.0f;

  glm::vec3 Eye() const;
  glm::mat4 View() const;
  glm::mat4 Projection(float aspect) const;
  glm::mat4 ViewProjection(float aspect) const { return Projection(aspect) * View(); }

  // Interaction: orbit by angles (pitch clamped), pan in the view plane by
  // a fraction of the distance, zoom by a factor (> 1 moves closer).
  void Orbit(float dyaw_rad, float dpitch_rad);
  void Pan(float right, float up);
  void Zoom(float factor);
  // Follow mode: keep the framing, move the target to `point`.
  void Follow(const glm::vec3& point) { target = point; }
  // Moves target and distance so the box [lo, hi] fits the view.
  void Frame(const glm::vec3& lo, const glm::vec3& hi, float aspect);
};

// Window-pixel position of a world point (x right, y down), or a negative
// depth flag when behind the camera: returns (x, y, ndc_z).
glm::vec3 ProjectToPixels(const Camera& cam, const glm::vec3& world, int width, int height);

}  // namespace ainb::renderer
