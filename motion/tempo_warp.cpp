#include "motion/tempo_warp.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "motion/error.h"
#include "motion/rotation.h"

namespace ainb::motion {

namespace {

// A clip's frames at the real times `times` (each in [0, FrameCount() - 1]):
// a whole time copies its frame bit for bit, others interpolate roots
// linearly and rotations by slerp.
Clip SampleAtTimes(const Clip& clip, const std::vector<double>& times, const char* name) {
  const int n = clip.FrameCount(), joints = clip.JointCount();
  ClipData d;
  d.fps = clip.Fps();
  d.skeleton = clip.GetSkeleton();
  d.root_translation_m.reserve(times.size());
  d.local_rotations.reserve(times.size() * joints);
  for (const double t : times) {
    if (t == std::floor(t)) {
      const int f = static_cast<int>(t);
      d.root_translation_m.push_back(clip.RootTranslation(f));
      for (int j = 0; j < joints; ++j) d.local_rotations.push_back(clip.Rotation(f, j));
      continue;
    }
    const int a = std::clamp(static_cast<int>(std::floor(t)), 0, n - 2);
    const float w = static_cast<float>(t - a);
    d.root_translation_m.push_back(clip.RootTranslation(a) * (1.0f - w) + clip.RootTranslation(a + 1) * w);
    for (int j = 0; j < joints; ++j) d.local_rotations.push_back(Slerp(clip.Rotation(a, j), clip.Rotation(a + 1, j), w));
  }
  return Clip::Create(std::move(d), name);
}

}  // namespace

Clip WarpTempo(const Clip& clip, int first, int count, int span) {
  const int n = clip.FrameCount();
  if (count < 1 || span < 1 || first < 1 || first + span >= n)
    throw Error("tempo warp: frames " + std::to_string(first) + " + " + std::to_string(span) + " do not fit a clip of " +
                std::to_string(n) + " frames with a frame on each side");
  // The time map's slope is 1 + (span - count) / (count + 1) * 6u(1 - u):
  // at u = 1/2 it is 1 + 1.5 (span - count) / (count + 1), which must stay > 0.
  if (2.0f * (count + 1) + 3.0f * (span - count) <= 0.0f)
    throw Error("tempo warp: " + std::to_string(count) + " frames cannot be sampled from " + std::to_string(span) +
                " without running time backwards");
  // Real frames are copied as they are (a time of exactly f samples frame f).
  std::vector<double> times;
  times.reserve(n - span + count);
  for (int f = 0; f < first; ++f) times.push_back(f);
  for (int k = 0; k < count; ++k) {
    const double u = static_cast<double>(k + 1) / (count + 1);
    times.push_back(first - 1 + (count + 1) * u + (span - count) * (3.0 * u * u - 2.0 * u * u * u));
  }
  for (int f = first + span; f < n; ++f) times.push_back(f);
  return SampleAtTimes(clip, times, "tempo-warped clip");
}

Clip SlowToStop(const Clip& clip, int first, int count, float end_rate) {
  const int n = clip.FrameCount();
  if (count < 1 || first < 1 || first + count >= n)
    throw Error("slow to stop: frames " + std::to_string(first) + " + " + std::to_string(count) + " do not fit a clip of " +
                std::to_string(n) + " frames with a frame after them");
  if (!(end_rate >= kMinStopRate && end_rate <= 1.0f))
    throw Error("slow to stop: the end rate must be in " + std::to_string(kMinStopRate) + "..1");
  const double e = end_rate;
  std::vector<double> times;
  times.reserve(n);
  for (int f = 0; f < first; ++f) times.push_back(f);
  for (int k = 0; k < count; ++k) {
    const double u = static_cast<double>(k + 1) / (count + 1);
    times.push_back(first - 1 + (count + 1) * (u - (1.0 - e) * (u * u * u - u * u * u * u / 2.0)));
  }
  const double at_end = first - 1 + (count + 1) * (1.0 + e) / 2.0;  // the map at u = 1
  for (int f = first + count; f < n; ++f) times.push_back(at_end + e * (f - first - count));
  return SampleAtTimes(clip, times, "slowed clip");
}

}  // namespace ainb::motion
