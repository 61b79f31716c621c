#include "motion/kinematics.h"

#include <cmath>

#include "motion/error.h"
#include "motion/rotation.h"

namespace ainb::motion {

bool ForwardKinematicsJob::Validate() const {
  if (!skeleton) return false;
  const size_t n = skeleton->names.size();
  return n > 0 && local_rotations.size() == n && global_positions_m.size() == n &&
         (global_rotations.empty() || global_rotations.size() == n);
}

bool ForwardKinematicsJob::Run() const {
  if (!Validate()) return false;
  const int n = skeleton->JointCount();
  // Use the output rotations as scratch when given; otherwise a small
  // stack buffer for the common sizes, heap beyond (never in practice).
  constexpr int kStack = 64;
  glm::quat stack[kStack];
  std::vector<glm::quat> heap;
  glm::quat* rot = global_rotations.empty() ? (n <= kStack ? stack : (heap.resize(n), heap.data()))
                                            : global_rotations.data();
  for (int j = 0; j < n; ++j) {
    const int p = skeleton->parents[j];
    if (p < 0) {
      rot[j] = local_rotations[j];
      global_positions_m[j] = root_translation_m;
    } else {
      rot[j] = rot[p] * local_rotations[j];
      global_positions_m[j] = global_positions_m[p] + rot[p] * skeleton->rest_offsets_m[j];
    }
  }
  return true;
}

std::vector<glm::vec3> GlobalPositions(const Clip& clip) {
  const int n = clip.JointCount();
  std::vector<glm::vec3> out(static_cast<size_t>(clip.FrameCount()) * n);
  for (int f = 0; f < clip.FrameCount(); ++f) {
    ForwardKinematicsJob job;
    job.skeleton = &clip.GetSkeleton();
    job.root_translation_m = clip.RootTranslation(f);
    job.local_rotations = clip.FrameRotations(f);
    job.global_positions_m = Span<glm::vec3>(out.data() + static_cast<size_t>(f) * n, n);
    job.Run();
  }
  return out;
}

std::vector<glm::quat> GlobalRotations(const Clip& clip) {
  const int n = clip.JointCount();
  std::vector<glm::quat> out(static_cast<size_t>(clip.FrameCount()) * n);
  std::vector<glm::vec3> pos(n);
  for (int f = 0; f < clip.FrameCount(); ++f) {
    ForwardKinematicsJob job;
    job.skeleton = &clip.GetSkeleton();
    job.root_translation_m = clip.RootTranslation(f);
    job.local_rotations = clip.FrameRotations(f);
    job.global_positions_m = pos;
    job.global_rotations = Span<glm::quat>(out.data() + static_cast<size_t>(f) * n, n);
    job.Run();
  }
  return out;
}

float RootHeadingRad(const Clip& clip, int frame) { return HeadingOfRotation(clip.Rotation(frame, 0)); }

float TotalHeadingChangeRad(const Clip& clip) {
  float total = 0.0f;
  for (int f = 1; f < clip.FrameCount(); ++f)
    total += WrapAngle(RootHeadingRad(clip, f) - RootHeadingRad(clip, f - 1));
  return total;
}

float MeanRootSpeedMS(const Clip& clip) { return MeanRootSpeedMS(clip, 0, clip.FrameCount() - 1); }

float MeanRootSpeedMS(const Clip& clip, int first, int last) {
  if (first >= last) return 0.0f;
  double dist = 0.0;
  for (int f = first + 1; f <= last; ++f) {
    const glm::vec3 d = clip.RootTranslation(f) - clip.RootTranslation(f - 1);
    dist += std::sqrt(d.x * d.x + d.z * d.z);
  }
  return static_cast<float>(dist * clip.Fps() / (last - first));
}

Clip TransformClip(const Clip& clip, float yaw_rad, const glm::vec3& offset_m) {
  ClipData d = clip.Data();
  const glm::quat r = QuatFromYaw(yaw_rad);
  const int n = clip.JointCount();
  for (int f = 0; f < clip.FrameCount(); ++f) {
    d.root_translation_m[f] = r * d.root_translation_m[f] + offset_m;
    glm::quat& q = d.local_rotations[static_cast<size_t>(f) * n];
    q = glm::normalize(r * q);
  }
  return Clip::Create(std::move(d));
}

Clip ScaleRootTranslation(const Clip& clip, float factor) {
  if (!(factor > 0.0f) || !std::isfinite(factor)) throw Error("scaling a root translation by " + std::to_string(factor));
  ClipData d = clip.Data();
  for (glm::vec3& t : d.root_translation_m) t *= factor;
  return Clip::Create(std::move(d));
}

double RootJitterM(const Clip& clip) {
  const int n = clip.FrameCount();
  if (n < 5) return 0.0;
  double sum = 0.0;
  for (int f = 2; f + 2 < n; ++f) {
    glm::dvec3 mean(0.0);
    for (int k = f - 2; k <= f + 2; ++k) mean += glm::dvec3(clip.RootTranslation(k));
    sum += glm::length(glm::dvec3(clip.RootTranslation(f)) - mean / 5.0);
  }
  return sum / (n - 4);
}

Clip Canonicalize(const Clip& clip, int frame) {
  if (frame < 0 || frame >= clip.FrameCount())
    throw Error("canonicalize: frame " + std::to_string(frame) + " is outside the clip's " +
                std::to_string(clip.FrameCount()) + " frames");
  const float yaw = RootHeadingRad(clip, frame);
  const glm::quat r = QuatFromYaw(-yaw);
  glm::vec3 p = r * clip.RootTranslation(frame);
  return TransformClip(clip, -yaw, glm::vec3(-p.x, 0.0f, -p.z));
}

Clip Resample(const Clip& clip, float target_fps) {
  if (!(target_fps > 0.0f)) throw Error("resample: target fps must be > 0");
  if (std::fabs(target_fps - clip.Fps()) < 1e-6f) return clip;
  const int n = clip.JointCount();
  const double out_frames = std::floor(static_cast<double>(clip.DurationS()) * target_fps + 1e-4) + 1.0;
  if (!(out_frames <= kMaxResampledFrames))
    throw Error("resample: " + std::to_string(clip.FrameCount()) + " frames at " + std::to_string(clip.Fps()) + " fps last " +
                std::to_string(clip.DurationS()) + " s, " + std::to_string(out_frames) + " frames at " +
                std::to_string(target_fps) + " fps (more than " + std::to_string(kMaxResampledFrames) +
                "): check the file's frame time");
  const int frames = static_cast<int>(out_frames);
  ClipData d;
  d.fps = target_fps;
  d.skeleton = clip.GetSkeleton();
  d.root_translation_m.resize(frames);
  d.local_rotations.resize(static_cast<size_t>(frames) * n);
  for (int f = 0; f < frames; ++f) {
    const float src = f / target_fps * clip.Fps();
    int a = static_cast<int>(std::floor(src));
    if (a >= clip.FrameCount() - 1) a = clip.FrameCount() - 1;
    const int b = std::min(a + 1, clip.FrameCount() - 1);
    const float t = b == a ? 0.0f : src - a;
    d.root_translation_m[f] = glm::mix(clip.RootTranslation(a), clip.RootTranslation(b), t);
    for (int j = 0; j < n; ++j)
      d.local_rotations[static_cast<size_t>(f) * n + j] = Slerp(clip.Rotation(a, j), clip.Rotation(b, j), t);
  }
  return Clip::Create(std::move(d));
}

std::vector<float> FlattenPoints(const std::vector<glm::vec3>& points) {
  std::vector<float> f(points.size() * 3);
  for (size_t i = 0; i < points.size(); ++i) {
    f[3 * i] = points[i].x;
    f[3 * i + 1] = points[i].y;
    f[3 * i + 2] = points[i].z;
  }
  return f;
}

}  // namespace ainb::motion
