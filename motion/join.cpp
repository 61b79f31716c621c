#include "motion/join.h"

#include <algorithm>

#include "motion/error.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {
// The same rotation with w >= 0: the short way round.
glm::quat Shortest(const glm::quat& q) { return q.w < 0.0f ? -q : q; }

float SmoothStep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
}  // namespace

Clip JoinTransition(const Clip& tr, const Clip& before, const Clip& after, JoinGaps* gaps) {
  if (tr.FrameCount() < 2 || before.FrameCount() < 2 || after.FrameCount() < 2)
    throw Error("join: transition and neighbours need at least 2 frames");
  const int n = tr.JointCount(), T = tr.FrameCount();
  if (before.JointCount() != n || after.JointCount() != n) throw Error("join: clips are on different skeletons");
  const int b1 = before.FrameCount() - 1;
  // Expected first frame: one step on from the history at its own velocity;
  // expected last frame: one step before the target at its velocity.
  const glm::vec3 want_start = before.RootTranslation(b1) + (before.RootTranslation(b1) - before.RootTranslation(b1 - 1));
  const glm::vec3 want_end = after.RootTranslation(0) - (after.RootTranslation(1) - after.RootTranslation(0));
  const glm::vec3 off_s = want_start - tr.RootTranslation(0), off_e = want_end - tr.RootTranslation(T - 1);
  if (gaps) {
    gaps->start_m = glm::length(off_s);
    gaps->end_m = glm::length(off_e);
  }
  std::vector<glm::quat> q_s(n), q_e(n);
  for (int j = 0; j < n; ++j) {
    // The rotation each end frame should have, consistent with the root:
    // one step on from the history at its own angular velocity (and one
    // step before the target at its), not the neighbour's pose itself,
    // which would hold the body still for a frame while the root moves on.
    const glm::quat b_last = before.Rotation(b1, j), b_prev = before.Rotation(b1 - 1, j);
    const glm::quat a_first = after.Rotation(0, j), a_next = after.Rotation(1, j);
    const glm::quat want_s = glm::normalize(Shortest(b_last * glm::inverse(b_prev)) * b_last);
    const glm::quat want_e = glm::normalize(glm::inverse(Shortest(a_next * glm::inverse(a_first))) * a_first);
    q_s[j] = glm::normalize(want_s * glm::inverse(tr.Rotation(0, j)));
    q_e[j] = glm::normalize(want_e * glm::inverse(tr.Rotation(T - 1, j)));
  }
  ClipData d = tr.Data();
  const glm::quat id(1, 0, 0, 0);
  for (int f = 0; f < T; ++f) {
    const float u = static_cast<float>(f) / (T - 1);
    const float w_s = 1.0f - SmoothStep(u), w_e = SmoothStep(u);
    d.root_translation_m[f] += w_s * off_s + w_e * off_e;
    for (int j = 0; j < n; ++j) {
      glm::quat& q = d.local_rotations[static_cast<size_t>(f) * n + j];
      q = glm::normalize(Slerp(id, q_e[j], w_e) * Slerp(id, q_s[j], w_s) * q);
    }
  }
  return Clip::Create(std::move(d), "joined transition");
}

}  // namespace ainb::motion
