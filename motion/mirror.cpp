#include "motion/mirror.h"

#include "motion/error.h"
#include "motion/skeleton.h"

namespace ainb::motion {

int CanonicalMirrorJoint(int joint) {
  // SMPL's order interleaves left and right: every "left_*" is followed by
  // its "right_*" (skeleton.h).
  switch (joint) {
    case kLeftHip: case kLeftKnee: case kLeftAnkle: case kLeftFoot: case kLeftCollar:
    case kLeftShoulder: case kLeftElbow: case kLeftWrist: case kLeftHand:
      return joint + 1;
    case kRightHip: case kRightKnee: case kRightAnkle: case kRightFoot: case kRightCollar:
    case kRightShoulder: case kRightElbow: case kRightWrist: case kRightHand:
      return joint - 1;
    default:
      return joint;
  }
}

glm::quat MirrorRotation(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }

Clip MirrorClip(const Clip& clip) {
  if (!IsCanonicalTopology(clip.GetSkeleton())) throw Error("mirror: the clip is not on the canonical skeleton");
  const ClipData& in = clip.Data();
  ClipData out = in;
  const int joints = clip.JointCount();
  auto reflect = [](glm::vec3 v) { return glm::vec3(-v.x, v.y, v.z); };
  for (int j = 0; j < joints; ++j)
    out.skeleton.rest_offsets_m[j] = reflect(in.skeleton.rest_offsets_m[CanonicalMirrorJoint(j)]);
  for (int f = 0; f < clip.FrameCount(); ++f) {
    out.root_translation_m[f] = reflect(in.root_translation_m[f]);
    for (int j = 0; j < joints; ++j)
      out.local_rotations[static_cast<size_t>(f) * joints + j] = MirrorRotation(clip.Rotation(f, CanonicalMirrorJoint(j)));
  }
  return Clip::Create(std::move(out), "mirror");
}

std::string MirrorContent(const std::string& content) {
  // Word-wise on '-' / '_' separators.
  std::string out, word;
  auto flush = [&] {
    out += word == "left" ? "right" : word == "right" ? "left" : word;
    word.clear();
  };
  for (char ch : content) {
    if (ch == '-' || ch == '_') {
      flush();
      out += ch;
    } else {
      word += ch;
    }
  }
  flush();
  return out;
}

int AppendMirroredClips(Dataset& d, Split split) {
  const size_t n = d.clips.size();
  int added = 0;
  d.clips.reserve(n * 2);
  for (size_t i = 0; i < n; ++i) {
    if (d.clips[i].split != split || d.clips[i].path.find(kMirroredPathSuffix) != std::string::npos) continue;
    DatasetClip m = d.clips[i];
    m.path += kMirroredPathSuffix;
    m.content = MirrorContent(m.content);
    m.clip = MirrorClip(d.clips[i].clip);
    d.clips.push_back(std::move(m));
    ++added;
  }
  return added;
}

}  // namespace ainb::motion
