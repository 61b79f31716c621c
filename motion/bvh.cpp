#include "motion/bvh.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

constexpr int kMaxJoints = 1024;
constexpr int kMaxDepth = 256;

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Cursor over the text with line tracking for messages.
class Reader {
 public:
  Reader(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(source_ + ": line " + std::to_string(line_) + ": " + what);
  }
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ >= text_.size();
  }
  // Next whitespace-delimited token; empty at the end.
  std::string_view Token() {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::string_view Peek() {
    const size_t p = pos_;
    const int l = line_;
    std::string_view t = Token();
    pos_ = p;
    line_ = l;
    return t;
  }
  // The rest of the current line, trimmed.
  std::string RestOfLine() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    size_t end = pos_;
    while (end > start && IsSpace(text_[end - 1])) --end;
    return std::string(text_.substr(start, end - start));
  }
  void Expect(std::string_view word) {
    std::string_view t = Token();
    if (t != word) Fail("expected '" + std::string(word) + "' but found " + Describe(t));
  }
  static std::string Describe(std::string_view t) { return t.empty() ? "end of file" : "'" + std::string(t.substr(0, 40)) + "'"; }

  // Parses one number token; accepts a leading '+', scientific notation.
  bool Number(float& out) {
    SkipSpace();
    if (pos_ >= text_.size()) return false;
    const char* first = text_.data() + pos_;
    const char* last = text_.data() + text_.size();
    if (*first == '+') ++first;
    auto [ptr, ec] = std::from_chars(first, last, out);
    if (ec != std::errc() || (ptr < last && !IsSpace(*ptr))) {
      if (ec == std::errc::result_out_of_range) {
        out = std::numeric_limits<float>::infinity();
        while (ptr < last && !IsSpace(*ptr)) ++ptr;
        pos_ = ptr - text_.data();
        return true;
      }
      return false;
    }
    pos_ = ptr - text_.data();
    return true;
  }
  float ExpectNumber(const char* what) {
    float v;
    if (!Number(v)) Fail(std::string("expected a number for ") + what + " but found " + Describe(Peek()));
    if (!std::isfinite(v)) Fail(std::string(what) + " is not a finite number");
    return v;
  }
  size_t Remaining() const { return text_.size() - pos_; }
  int Line() const { return line_; }

 private:
  std::string_view text_;
  const std::string& source_;
  size_t pos_ = 0;
  int line_ = 1;
};

bool ParseChannel(std::string_view t, Channel& c) {
  static const std::pair<std::string_view, Channel> kNames[] = {
      {"Xposition", Channel::kXpos}, {"Yposition", Channel::kYpos}, {"Zposition", Channel::kZpos},
      {"Xrotation", Channel::kXrot}, {"Yrotation", Channel::kYrot}, {"Zrotation", Channel::kZrot}};
  for (const auto& [name, ch] : kNames) {
    if (t.size() == name.size()) {
      bool eq = true;
      for (size_t i = 0; i < t.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(t[i])) != std::tolower(static_cast<unsigned char>(name[i]))) eq = false;
      if (eq) {
        c = ch;
        return true;
      }
    }
  }
  return false;
}

glm::vec3 ReadOffset(Reader& r) {
  r.Expect("OFFSET");
  glm::vec3 o;
  o.x = r.ExpectNumber("OFFSET x");
  o.y = r.ExpectNumber("OFFSET y");
  o.z = r.ExpectNumber("OFFSET z");
  return o;
}

void ParseJointBody(Reader& r, RawClip& clip, int index, int depth) {
  if (depth > kMaxDepth) r.Fail("joint hierarchy is nested deeper than " + std::to_string(kMaxDepth));
  r.Expect("{");
  clip.joints[index].offset = ReadOffset(r);
  r.Expect("CHANNELS");
  const float count_f = r.ExpectNumber("CHANNELS count");
  // Compare as float first: casting an out-of-range float to int is UB.
  if (count_f != 3.0f && count_f != 6.0f)
    r.Fail("joint '" + clip.joints[index].name + "' declares " + std::to_string(count_f).substr(0, 12) +
           " channels; BVH joints must have 3 or 6");
  const int count = static_cast<int>(count_f);
  for (int i = 0; i < count; ++i) {
    std::string_view t = r.Token();
    Channel c;
    if (!ParseChannel(t, c)) r.Fail("joint '" + clip.joints[index].name + "': unknown channel " + Reader::Describe(t));
    for (Channel existing : clip.joints[index].channels)
      if (existing == c) r.Fail("joint '" + clip.joints[index].name + "' lists channel " + std::string(t) + " twice");
    clip.joints[index].channels.push_back(c);
  }
  clip.joints[index].first_channel = clip.channels_per_frame;
  clip.channels_per_frame += count;
  while (true) {
    std::string_view t = r.Token();
    if (t == "}") return;
    if (t == "JOINT") {
      if (static_cast<int>(clip.joints.size()) >= kMaxJoints) r.Fail("more than " + std::to_string(kMaxJoints) + " joints");
      std::string name = r.RestOfLine();
      if (name.empty()) r.Fail("JOINT without a name");
      RawJoint j;
      j.name = name;
      j.parent = index;
      clip.joints.push_back(j);
      ParseJointBody(r, clip, static_cast<int>(clip.joints.size()) - 1, depth + 1);
    } else if (t == "End") {
      r.Expect("Site");
      r.Expect("{");
      clip.joints[index].has_end_site = true;
      clip.joints[index].end_site_offset = ReadOffset(r);
      r.Expect("}");
    } else {
      r.Fail("expected JOINT, End Site or '}' but found " + Reader::Describe(t));
    }
  }
}

// Guesses metres per file unit from the longest path from the body's first
// branching joint (the first with two or more children: the pelvis in every
// hierarchy seen) to a leaf. The joints above it only place the body: the
// Bandai-Namco files' joint_Root holds the Hips 4.6 m (460 units) from the
// origin in the rest pose, which counted as body size would make their
// centimetres millimetres. Without a branching joint, paths start at the root.
float GuessUnitScale(const RawClip& clip) {
  const size_t n = clip.joints.size();
  std::vector<int> children(n, 0);
  for (const RawJoint& j : clip.joints)
    if (j.parent >= 0) ++children[j.parent];
  size_t body = 0;
  for (size_t i = 0; i < n; ++i)
    if (children[i] >= 2) {
      body = i;
      break;
    }
  // Parents come before children, so one pass measures every path.
  std::vector<float> path(n, -1.0f);  // -1: not below the body joint
  float longest = 0.0f;
  for (size_t i = body; i < n; ++i) {
    const int p = clip.joints[i].parent;
    if (i == body) path[i] = 0.0f;
    else if (p >= 0 && path[p] >= 0.0f) path[i] = path[p] + glm::length(clip.joints[i].offset);
    else continue;
    const float leaf = path[i] + (clip.joints[i].has_end_site ? glm::length(clip.joints[i].end_site_offset) : 0.0f);
    longest = std::max(longest, leaf);
  }
  // A human's pelvis-to-hand or pelvis-to-head path is ~0.7-1.1 m.
  if (longest > 300.0f) return 0.001f;  // millimetres
  if (longest > 30.0f) return 0.01f;   // centimetres
  if (longest > 4.0f) return 0.0254f;  // inches
  return 1.0f;                         // metres
}

}  // namespace

const std::vector<std::string>& BvhUnitNames() {
  static const std::vector<std::string> n = {"auto", "m", "cm", "mm", "in"};
  return n;
}

float BvhUnitScaleM(const std::string& name) {
  if (name == "auto") return 0.0f;
  if (name == "m") return 1.0f;
  if (name == "cm") return 0.01f;
  if (name == "mm") return 0.001f;
  if (name == "in") return 0.0254f;
  throw Error("unknown length unit '" + name + "' (auto, m, cm, mm or in)");
}

int RawClip::Find(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

float RawClip::Value(int frame, int joint, Channel channel) const {
  const RawJoint& j = joints[joint];
  for (size_t c = 0; c < j.channels.size(); ++c)
    if (j.channels[c] == channel)
      return values[static_cast<size_t>(frame) * channels_per_frame + j.first_channel + c];
  return 0.0f;
}

glm::vec3 RawClip::LocalTranslation(int frame, int joint) const {
  const RawJoint& j = joints[joint];
  glm::vec3 t = j.offset;
  if (frame < 0) return t;
  const float* v = &values[static_cast<size_t>(frame) * channels_per_frame + j.first_channel];
  for (size_t c = 0; c < j.channels.size(); ++c) {
    switch (j.channels[c]) {
      case Channel::kXpos: t.x = v[c]; break;
      case Channel::kYpos: t.y = v[c]; break;
      case Channel::kZpos: t.z = v[c]; break;
      default: break;
    }
  }
  return t;
}

glm::quat RawClip::LocalRotation(int frame, int joint) const {
  glm::quat q(1, 0, 0, 0);
  if (frame < 0) return q;
  const RawJoint& j = joints[joint];
  const float* v = &values[static_cast<size_t>(frame) * channels_per_frame + j.first_channel];
  constexpr float kDeg = 3.14159265358979323846f / 180.0f;
  for (size_t c = 0; c < j.channels.size(); ++c) {
    switch (j.channels[c]) {
      case Channel::kXrot: q = q * glm::angleAxis(v[c] * kDeg, glm::vec3(1, 0, 0)); break;
      case Channel::kYrot: q = q * glm::angleAxis(v[c] * kDeg, glm::vec3(0, 1, 0)); break;
      case Channel::kZrot: q = q * glm::angleAxis(v[c] * kDeg, glm::vec3(0, 0, 1)); break;
      default: break;
    }
  }
  return q;
}

void RawClip::GlobalPose(int frame, std::vector<glm::vec3>& positions_m, std::vector<glm::quat>& rotations) const {
  positions_m.resize(joints.size());
  rotations.resize(joints.size());
  // Z-up files are turned to Y-up by a -90 degree rotation about X.
  const glm::quat up_fix = up_axis == 2 ? glm::angleAxis(-1.57079632679f, glm::vec3(1, 0, 0)) : glm::quat(1, 0, 0, 0);
  for (size_t i = 0; i < joints.size(); ++i) {
    const int p = joints[i].parent;
    const glm::vec3 t = LocalTranslation(frame, static_cast<int>(i)) * unit_scale_m;
    const glm::quat r = LocalRotation(frame, static_cast<int>(i));
    if (p < 0) {
      rotations[i] = up_fix * r;
      positions_m[i] = up_fix * t;
    } else {
      rotations[i] = rotations[p] * r;
      positions_m[i] = positions_m[p] + rotations[p] * t;
    }
  }
}

RawClip ParseBvh(std::string_view text, const std::string& source, const BvhImportOptions& options) {
  RawClip clip;
  clip.source = source;
  // A UTF-8 byte-order mark (editors on Windows write one) is not content.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  Reader r(text, source);
  if (r.AtEnd()) throw Error(source + ": file is empty");
  r.Expect("HIERARCHY");
  r.Expect("ROOT");
  RawJoint root;
  root.name = r.RestOfLine();
  if (root.name.empty()) r.Fail("ROOT without a name");
  clip.joints.push_back(root);
  ParseJointBody(r, clip, 0, 0);
  if (r.Peek() == "ROOT") r.Fail("more than one ROOT is not supported");
  r.Expect("MOTION");
  r.Expect("Frames:");
  const float frames_f = r.ExpectNumber("Frames");
  if (frames_f < 0 || frames_f != std::floor(frames_f) || frames_f > 1e9f) r.Fail("Frames must be a whole number >= 0");
  clip.frame_count = static_cast<int>(frames_f);
  r.Expect("Frame");
  r.Expect("Time:");
  const float frame_time = r.ExpectNumber("Frame Time");
  if (!(frame_time > 0.0f)) r.Fail("Frame Time must be > 0 seconds");
  clip.fps = 1.0f / frame_time;
  // Snap to a whole frame rate when the file rounds 1/fps (0.0333333 -> 30).
  if (std::fabs(clip.fps - std::round(clip.fps)) < 1e-3f * clip.fps) clip.fps = std::round(clip.fps);
  if (clip.frame_count == 0) throw Error(source + ": the file declares 0 frames of motion");

  const size_t needed = static_cast<size_t>(clip.frame_count) * clip.channels_per_frame;
  // Every value takes at least two bytes of text ("0 "): never reserve more
  // than the remaining text could hold.
  clip.values.reserve(std::min(needed, r.Remaining() / 2 + 1));
  for (size_t i = 0; i < needed; ++i) {
    float v;
    if (!r.Number(v)) {
      if (r.AtEnd()) {
        const size_t full = i / clip.channels_per_frame;
        throw Error(source + ": truncated: the header declares " + std::to_string(clip.frame_count) + " frames of " +
                    std::to_string(clip.channels_per_frame) + " values, but the data ends after " +
                    std::to_string(full) + " complete frame" + (full == 1 ? "" : "s"));
      }
      r.Fail("expected a number in frame " + std::to_string(i / clip.channels_per_frame) + " but found " +
             Reader::Describe(r.Peek()));
    }
    if (!std::isfinite(v)) {
      const size_t frame = i / clip.channels_per_frame, ch = i % clip.channels_per_frame;
      r.Fail("value " + std::to_string(ch) + " of frame " + std::to_string(frame) + " is not finite (NaN or infinity)");
    }
    clip.values.push_back(v);
  }
  if (!r.AtEnd())
    r.Fail("more values than the header's " + std::to_string(clip.frame_count) + " frames of " +
           std::to_string(clip.channels_per_frame) + " channels (wrong channel count or Frames?)");
  clip.unit_scale_m = options.unit_scale_m > 0.0f ? options.unit_scale_m : GuessUnitScale(clip);
  return clip;
}

RawClip ReadBvhFile(const std::string& path, const BvhImportOptions& options) {
  const std::string bytes = ReadFileBytes(path);
  return ParseBvh(bytes, path, options);
}

Clip RawToClip(const RawClip& raw) {
  ClipData d;
  d.fps = raw.fps;
  const int n = static_cast<int>(raw.joints.size());
  for (int j = 0; j < n; ++j) {
    d.skeleton.names.push_back(raw.joints[j].name);
    d.skeleton.parents.push_back(raw.joints[j].parent);
    d.skeleton.rest_offsets_m.push_back(raw.LocalTranslation(0, j) * raw.unit_scale_m);
  }
  std::vector<glm::vec3> pos;
  std::vector<glm::quat> rot;
  d.root_translation_m.resize(raw.frame_count);
  d.local_rotations.resize(static_cast<size_t>(raw.frame_count) * n);
  const glm::quat up_fix = raw.up_axis == 2 ? glm::angleAxis(-1.57079632679f, glm::vec3(1, 0, 0)) : glm::quat(1, 0, 0, 0);
  for (int f = 0; f < raw.frame_count; ++f) {
    d.root_translation_m[f] = up_fix * (raw.LocalTranslation(f, 0) * raw.unit_scale_m);
    for (int j = 0; j < n; ++j) {
      glm::quat q = raw.LocalRotation(f, j);
      if (j == 0) q = up_fix * q;
      d.local_rotations[static_cast<size_t>(f) * n + j] = q;
    }
  }
  return Clip::Create(std::move(d), raw.source);
}

std::string WriteBvh(const Clip& clip) {
  const Skeleton& s = clip.GetSkeleton();
  const int n = s.JointCount();
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) children[s.parents[j]].push_back(j);
  std::string out = "HIERARCHY\n";
  char buf[256];
  constexpr float kCm = 100.0f;
  std::vector<int> file_order;  // joints in the order the hierarchy lists them
  std::function<void(int, int)> write_joint = [&](int j, int depth) {
    file_order.push_back(j);
    const std::string ind(depth * 2, ' ');
    out += ind + (j == 0 ? "ROOT " : "JOINT ") + s.names[j] + "\n" + ind + "{\n";
    const glm::vec3 o = j == 0 ? glm::vec3(0.0f) : s.rest_offsets_m[j] * kCm;
    std::snprintf(buf, sizeof buf, "%s  OFFSET %.9g %.9g %.9g\n", ind.c_str(), o.x, o.y, o.z);
    out += buf;
    out += ind + (j == 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                         : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
    for (int c : children[j]) write_joint(c, depth + 1);
    if (children[j].empty()) {
      // End Site continues the incoming bone by a short stub (cosmetic).
      glm::vec3 e = glm::length(s.rest_offsets_m[j]) > 1e-6f ? glm::normalize(s.rest_offsets_m[j]) * 5.0f
                                                              : glm::vec3(0, 5, 0);
      std::snprintf(buf, sizeof buf, "%s  End Site\n%s  {\n%s    OFFSET %.9g %.9g %.9g\n%s  }\n", ind.c_str(),
                    ind.c_str(), ind.c_str(), e.x, e.y, e.z, ind.c_str());
      out += buf;
    }
    out += ind + "}\n";
  };
  write_joint(0, 0);
  std::snprintf(buf, sizeof buf, "MOTION\nFrames: %d\nFrame Time: %.9g\n", clip.FrameCount(), 1.0 / clip.Fps());
  out += buf;
  const char order[3] = {'Z', 'X', 'Y'};
  for (int f = 0; f < clip.FrameCount(); ++f) {
    const glm::vec3 t = clip.RootTranslation(f) * kCm;
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g", t.x, t.y, t.z);
    out += buf;
    for (int j : file_order) {
      const glm::vec3 e = EulerDegFromQuat(clip.Rotation(f, j), order);
      std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g", e[0], e[1], e[2]);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

void WriteBvhFile(const Clip& clip, const std::string& path) { WriteFileAtomic(path, WriteBvh(clip)); }

}  // namespace ainb::motion
