// Forward kinematics, heading, canonicalisation and resampling.
#pragma once

#include <vector>

#include "motion/clip.h"
#include "motion/span.h"

namespace ainb::motion {

// Local-to-global job for one pose. Allocates nothing; writes caller-owned
// outputs. Positions in metres, world frame.
struct ForwardKinematicsJob {
  const Skeleton* skeleton = nullptr;
  glm::vec3 root_translation_m{0.0f};       // replaces the root's rest offset
  Span<const glm::quat> local_rotations;    // JointCount() unit quaternions
  Span<glm::vec3> global_positions_m;       // out: JointCount()
  Span<glm::quat> global_rotations;         // out, optional: empty or JointCount()

  // True when the inputs and outputs have consistent sizes.
  bool Validate() const;
  // Runs the job; returns false (and writes nothing) when Validate() fails.
  bool Run() const;
};

// Global joint positions of every frame, frame-major (frames * joints), m.
std::vector<glm::vec3> GlobalPositions(const Clip& clip);
// Global joint rotations of every frame, frame-major.
std::vector<glm::quat> GlobalRotations(const Clip& clip);

// Heading (yaw about +Y, radians, 0 = facing +Z) of the root at a frame,
// from the root's rotation. For the canonical skeleton the pelvis faces +Z
// in rest, so this is the body's facing direction.
float RootHeadingRad(const Clip& clip, int frame);
// Sum of the wrapped frame-to-frame heading changes (unwrapped total),
// radians; positive = turning left (counter-clockwise seen from above).
float TotalHeadingChangeRad(const Clip& clip);
// Mean horizontal (XZ) root speed over the clip, m/s; 0 for one frame.
float MeanRootSpeedMS(const Clip& clip);
// The same over the frame pairs (first, last] (0 <= first, last < frames);
// 0 when first >= last.
float MeanRootSpeedMS(const Clip& clip, int first, int last);

// Moves the whole clip rigidly so that at `frame` the root is at the origin
// in X and Z (height kept) and its heading is 0 (facing +Z).
Clip Canonicalize(const Clip& clip, int frame);
// Rotates the whole clip about the world Y axis through the origin by yaw_rad
// and then translates it by offset_m.
Clip TransformClip(const Clip& clip, float yaw_rad, const glm::vec3& offset_m);
// Motion made for legs of one length carried by legs `factor` times as long
// (> 0): the root translation scaled about the origin, so the body stands
// on the floor and strides as far as its legs reach; rotations kept bit for
// bit.
Clip ScaleRootTranslation(const Clip& clip, float factor);
// Frame-to-frame jitter of the root, metres: the mean over frames f of
// |root(f) - mean of root(f-2 .. f+2)| (3D), over the frames with two
// neighbours each side; 0 for clips of fewer than 5 frames. A root moving
// at constant velocity scores 0; one flipping +-a about such a path, 0.8 a.
// Real motion of the shared mocap: 0.1 cm (a bow) to 0.6 cm (a punch).
double RootJitterM(const Clip& clip);

// The most frames Resample makes: 1e6 frames (9.3 hours at 30 fps, ~400 MB
// on the canonical skeleton); a longer result is an error naming the frame
// rate, since a tiny file with an absurd frame time must not exhaust memory.
constexpr double kMaxResampledFrames = 1e6;

// Resamples to target_fps (> 0): root translations linearly, rotations by
// slerp. Keeps the duration: frames = floor(duration * fps) + 1.
Clip Resample(const Clip& clip, float target_fps);

// Points as x, y, z floats in a row (3 per point), e.g. for tensors and
// glTF buffers.
std::vector<float> FlattenPoints(const std::vector<glm::vec3>& points);

}  // namespace ainb::motion
