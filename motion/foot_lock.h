// Foot-lock cleanup: keeps each planted foot where it landed, by two-bone leg
// IK, on clips of the canonical skeleton. Runtime maths only (no files).
//
// For each leg, a contact run of its toe (contact flags as from
// motion/contacts.h or a model's own contact head) fixes the toe's
// horizontal position where the run began (its height stays as generated:
// within the contact band while planted, free to rise at lift-off), and the ankle sits where the generated foot orientation puts it
// around the held toe (flat foot and heel-off alike: the sole keeps its
// generated attitude); a run of the ankle before the toe lands (heel strike)
// fixes the ankle horizontally (with `heel_pivot`, the floor point below it,
// the ankle rolling about that point as the foot comes down), and the toe's
// run then starts where the held ankle puts the toe, so the hand-over does
// not jump. After a run ends its lock eases out
// over `blend_frames` (smoothstep), so the foot rejoins the generated motion
// without a pop (or, with `fade_release`, the correction it made on its last
// frame fades on top of the generated motion); a run starts where the foot
// already is, so no ease-in is needed. The hip-knee-ankle chain is solved
// analytically with the knee kept on the side the input pose bends it to
// (its pole); bone lengths never change (only rotations are written). A hold
// the body has moved away from (the hip farther from it than
// `release_reach_fraction` of the leg, or about to be) is let go there and the foot steps: it
// travels (smoothstep across, a sine arc `step_height_m` up) to where its
// generated ankle will be half a step's time after landing, and is held there
// anew, instead of trailing behind a stretched leg for the rest of the run or
// sliding back along the floor; a hold far from where a fixed end context
// holds the foot steps there too (`end_slide_limit_m`), once the end is a
// step's time away and its spot within the leg's reach; a body that leaves
// such a hold first gets steps along before it. A target still beyond the
// leg's reach is approached as far as the leg allows and reported. The root, the spine, the
// arms and every frame before
// `first_editable` (the history) are copied unchanged.
#pragma once

#include <cstdint>
#include <vector>

#include "motion/clip.h"
#include "motion/contacts.h"
#include "motion/span.h"

namespace ainb::motion {

struct FootLockParams {
  // Frames over which a lock eases out after its contact run ends (>= 0);
  // more where the foot must travel farther to rejoin the generated motion.
  int blend_frames = 4;
  // false: a lock easing out blends the foot from its hold towards the
  // generated motion, so a foot lifting off is held back against its swing
  // at first; true: the correction the run ended with fades on top of the
  // generated motion, so the foot keeps its swing. true changes real motion
  // less and leaves fewer legs out of reach in in-betweening, but a foot
  // that glides on the floor (inertialization's) then glides on: its locked
  // T20 sliding doubles. Chosen on the validation split
  // (docs/foot_lock.md, "Ease-out and heel holds").
  bool fade_release = false;
  // The fastest the foot may travel, beyond its generated motion, while a
  // lock eases out (m/s): a foot held far behind catches up over more frames
  // instead of popping.
  float max_catch_up_m_s = 1.5f;
  // A target farther from the hip than this fraction of the thigh + shin
  // length is out of reach: the leg extends to it and the frame is reported.
  float max_reach_fraction = 0.999f;
  // A planted foot is let go when its hold is farther from the hip than this
  // fraction of the thigh + shin length, (0, 1]; 1 = only once it is out of
  // reach (docs/foot_lock.md: 0.98 let go of ordinary stances).
  float release_reach_fraction = 1.0f;
  // ... or when it will be, within this many frames while its contact run
  // lasts (>= 0): the step is then under way before the leg runs out,
  // instead of starting from a foot the leg can no longer reach. Chosen on
  // the validation split (docs/foot_lock.md: 2 and more let go of too
  // many stances).
  int release_lookahead_frames = 1;
  // true: an ankle in contact while its toe is up (heel strike, or the heel
  // last down) is held too, where its run began; false: a foot is held only
  // from its toe's landing on. Real heels still roll forward until the toe
  // lands, so holding them is most of what the lock changes in real motion
  // (its FID cost there), but generated heels slide before their toes land,
  // and without heel holds the prediction's locked transitions slide 40%
  // more. Chosen on the validation split (docs/foot_lock.md, "Ease-out and
  // heel holds").
  bool heel_holds = true;
  // With heel holds, what an ankle's hold keeps still: false = the ankle
  // joint itself; true = the floor point below the ankle where the hold
  // began, carried with the foot, so the ankle rolls forward about it as the
  // foot comes down from its heel strike (a real heel's roll), and the toe
  // lands where that puts it rather than a few cm behind. true halves what
  // the lock changes in real motion (its FID cost there), but generated feet
  // turn more while their heels are down, and the pivot passes that on to
  // the ankle: the locked AinB-VAE rows slide 20-40% more (still below real
  // motion). Chosen on the validation split (docs/foot_lock.md, "Ease-out
  // and heel holds"); `ainb convert --foot-lock --heel-pivot` for motion
  // capture.
  bool heel_pivot = false;
  // false: every hold lasts its whole contact run (no steps), as the lock
  // did before steps existed; kept to measure what steps change.
  bool steps = true;
  // How high a stepping foot is lifted at the middle of its step (m, >= 0);
  // its toe is also kept swing_clearance_m up wherever the step moves it at
  // GMD's skating speed or faster (a toe-down or sunken generated foot would
  // drag its toe at take-off and landing).
  float step_height_m = 0.1f;
  // A contact run lasting into a fixed end context (in-betweening) moves its
  // hold evenly to where the end context holds the joint when that is at
  // most this far away horizontally (m, >= 0); farther, the foot stays held
  // and steps there instead, landing just before the end context (with
  // `steps` only): a foot does not skate across the floor to meet it.
  // Chosen on the validation split (docs/foot_lock.md, "End steps" and
  // "Landing frames": 10 cm before the landing frames, 5 cm with them).
  float end_slide_limit_m = 0.05f;
  // A toe not held that moves over the floor faster than the skating speed
  // is lifted up to this height (m, >= 0; 0 = never), fully from the
  // contact speed on (motion/contacts.h's thresholds): a swing foot does not
  // drag along the floor. Default: the rule's toe contact height.
  float swing_clearance_m = ContactParams{}.toe_height_threshold_m;
  // LockFeet without contact flags finds them with motion/contacts.h's rule
  // with this horizontal speed limit (m/s) instead of the rule's 1 m/s:
  // generated feet skate faster than real planted ones ever move, and a low
  // toe is planted, not flying. Chosen on the validation split (docs/foot_lock.md).
  float contact_speed_m_s = 2.0f;
  // ... and each of those runs begins after its landing: up to this many of
  // its first frames (>= 0) where the foot is still slowing down from the
  // rule's own contact speed (1 m/s) or faster are the foot coming down, not
  // planted, so the hold starts where it settles instead of short of it (a
  // real foot lands in 1-2 frames at 30 fps; one that keeps slowing longer
  // skates and is held). 0 = runs as the speed limit gives them. Chosen on
  // the validation split (docs/foot_lock.md, "Landing frames").
  int landing_frames = 2;
};

// One clip through the lock. Allocates nothing.
struct FootLockJob {
  FootLockParams params;
  const Skeleton* skeleton = nullptr;       // canonical topology
  int frame_count = 0;                      // >= 1
  float fps = 30.0f;                        // > 0
  int first_editable = 0;                   // frames [0, first_editable) are copied (a history)
  // Frames [end_editable, frame_count) are copied too (an end context); -1 =
  // none. A contact run lasting into them moves its lock evenly from where
  // it began to where the end context holds the foot.
  int end_editable = -1;
  Span<const glm::vec3> root_translation_m; // frame_count
  Span<const glm::quat> local_rotations;    // frame_count * 24, input
  Span<const uint8_t> contact;              // frame_count * 4: L ankle, L toe, R ankle, R toe (0/1)
  Span<glm::quat> out_local_rotations;      // out: frame_count * 24 (may not alias the input)
  Span<uint8_t> unreachable;                // out: frame_count * 2 (left, right leg): 1 = out of reach
  // Work space for three poses' forward kinematics.
  Span<glm::vec3> scratch_positions;        // >= 72
  Span<glm::quat> scratch_rotations;        // >= 72

  bool Validate() const;
  // Returns false (writing nothing) when Validate() fails.
  bool Run() const;
};

struct FootLockResult {
  Clip clip;
  int unreachable_frames = 0;  // frames where either leg could not reach its lock
};
// The contacts LockFeet finds without flags: motion/contacts.h's rule with
// the lock's speed limit (params.contact_speed_m_s), each run without its
// landing frames (params.landing_frames). frames * 4.
std::vector<uint8_t> LockContacts(const Clip& clip, const FootLockParams& params = {});

// The job on a whole clip (allocating wrapper). `contact` as for the job;
// empty = LockContacts(clip, params).
FootLockResult LockFeet(const Clip& clip, int first_editable, const std::vector<uint8_t>& contact = {},
                        const FootLockParams& params = {}, int end_editable = -1);

}  // namespace ainb::motion
