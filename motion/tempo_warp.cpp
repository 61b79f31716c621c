#include "motion/tempo_warp.h"

#include <cmath>
#include <string>

#include "motion/error.h"
#include "motion/rotation.h"

namespace ainb::motion {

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
  const int joints = clip.JointCount();
  ClipData d;
  d.fps = clip.Fps();
  d.skeleton = clip.GetSkeleton();
  const int out_frames = n - span + count;
  d.root_translation_m.reserve(out_frames);
  d.local_rotations.reserve(static_cast<size_t>(out_frames) * joints);
  auto copy_frame = [&](int f) {
    d.root_translation_m.push_back(clip.RootTranslation(f));
    for (int j = 0; j < joints; ++j) d.local_rotations.push_back(clip.Rotation(f, j));
  };
  for (int f = 0; f < first; ++f) copy_frame(f);
  for (int k = 0; k < count; ++k) {
    const double u = static_cast<double>(k + 1) / (count + 1);
    const double t = first - 1 + (count + 1) * u + (span - count) * (3.0 * u * u - 2.0 * u * u * u);
    const int a = std::min(static_cast<int>(std::floor(t)), n - 2);
    const float w = static_cast<float>(t - a);
    d.root_translation_m.push_back(clip.RootTranslation(a) * (1.0f - w) + clip.RootTranslation(a + 1) * w);
    for (int j = 0; j < joints; ++j) d.local_rotations.push_back(Slerp(clip.Rotation(a, j), clip.Rotation(a + 1, j), w));
  }
  for (int f = first + span; f < n; ++f) copy_frame(f);
  return Clip::Create(std::move(d), "tempo-warped clip");
}

}  // namespace ainb::motion
