// Left-right mirroring (motion/mirror.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/import.h"
#include "motion/kinematics.h"
#include "motion/mirror.h"
#include "motion/skeleton.h"
#include "test_support.h"

using namespace ainb::motion;

TEST(Mirror, JointMapIsAnInvolutionSwappingLeftAndRightNames) {
  const auto& names = CanonicalJointNames();
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    const int m = CanonicalMirrorJoint(j);
    ASSERT_GE(m, 0);
    ASSERT_LT(m, kCanonicalJointCount);
    EXPECT_EQ(CanonicalMirrorJoint(m), j) << names[j];
    std::string expect = names[j];
    if (expect.rfind("left", 0) == 0) {
      expect.replace(0, 4, "right");
    } else if (expect.rfind("right", 0) == 0) {
      expect.replace(0, 5, "left");
    }
    EXPECT_EQ(names[m], expect);
    // The parent of the mirror is the mirror of the parent.
    if (j > 0) {
      EXPECT_EQ(CanonicalParents()[m], CanonicalMirrorJoint(CanonicalParents()[j])) << names[j];
    }
  }
}

TEST(Mirror, TwiceIsIdentityAndPositionsReflect) {
  BuiltinWalkParams p;
  p.turn_deg = 60.0f;
  const Clip clip = MakeBuiltinWalk(p);
  const Clip m = MirrorClip(clip);
  const Clip back = MirrorClip(m);
  ASSERT_EQ(back.FrameCount(), clip.FrameCount());
  for (int f = 0; f < clip.FrameCount(); ++f) {
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(back.RootTranslation(f)[k], clip.RootTranslation(f)[k], 1e-5f);
    for (int j = 0; j < clip.JointCount(); ++j) {
      const glm::quat a = back.Rotation(f, j), b = clip.Rotation(f, j);
      for (int k = 0; k < 4; ++k) ASSERT_NEAR(a[k], b[k], 1e-5f) << "frame " << f << " joint " << j;
    }
  }
  // Every joint of the mirror sits where its mirror joint was, reflected.
  const std::vector<glm::vec3> g = GlobalPositions(clip), gm = GlobalPositions(m);
  const int J = clip.JointCount();
  for (int f = 0; f < clip.FrameCount(); ++f)
    for (int j = 0; j < J; ++j) {
      const glm::vec3 a = gm[f * J + j], b = g[f * J + CanonicalMirrorJoint(j)];
      ASSERT_NEAR(a.x, -b.x, 1e-4f);
      ASSERT_NEAR(a.y, b.y, 1e-4f);
      ASSERT_NEAR(a.z, b.z, 1e-4f);
    }
  // Turning the other way by the same amount.
  EXPECT_NEAR(TotalHeadingChangeRad(m), -TotalHeadingChangeRad(clip), 1e-4f);
  EXPECT_GT(std::fabs(TotalHeadingChangeRad(clip)), 0.5f);
}

TEST(Mirror, RefusesOtherSkeletons) {
  const Clip clip = MakeBuiltinWalk();
  ClipData d = clip.Data();
  std::swap(d.skeleton.names[1], d.skeleton.names[2]);
  EXPECT_THROW(MirrorClip(Clip::Create(d)), Error);
}

TEST(Mirror, ContentLabels) {
  EXPECT_EQ(MirrorContent("walk-turn-left"), "walk-turn-right");
  EXPECT_EQ(MirrorContent("walk-right"), "walk-left");
  EXPECT_EQ(MirrorContent("kick"), "kick");
  EXPECT_EQ(MirrorContent("leftover"), "leftover");
  EXPECT_EQ(MirrorContent("a_left"), "a_right");
}

TEST(Mirror, AppendsMirroredCopiesOfOneSplitOnly) {
  Dataset d;
  for (int i = 0; i < 3; ++i) {
    d.clips.push_back(DatasetClip{"clip" + std::to_string(i) + ".bvh", "dataset-2", "walk-turn-left", "active", Gait::kWalk,
                                  i == 2 ? Split::kTest : Split::kTrain, MakeBuiltinWalk()});
  }
  EXPECT_EQ(AppendMirroredClips(d, Split::kTrain), 2);
  ASSERT_EQ(d.clips.size(), 5u);
  EXPECT_EQ(d.clips[3].path, std::string("clip0.bvh") + kMirroredPathSuffix);
  EXPECT_EQ(d.clips[3].content, "walk-turn-right");
  EXPECT_EQ(d.clips[3].split, Split::kTrain);
  EXPECT_EQ(d.clips[4].gait, Gait::kWalk);
  // Mirrored copies are not mirrored again.
  EXPECT_EQ(AppendMirroredClips(d, Split::kTrain), 2);
  EXPECT_EQ(d.clips.size(), 7u);
}

// A real walk turning left, mirrored, analyses as a turn right of the same
// size, with the left foot's contacts on the right foot and vice versa.
TEST(Mirror, RealTurnLeftBecomesTurnRightWithSwappedContacts) {
  AINB_REQUIRE_SHARED_DATA(root);
  ImportOptions o;
  o.target_fps = 30.0f;
  const Clip clip = ImportClip(root + "/dataset-2/data/dataset-2_walk-turn-left_active_001.bvh", o).clip;
  const Clip m = MirrorClip(clip);
  const float turn = TotalHeadingChangeRad(clip), turn_m = TotalHeadingChangeRad(m);
  EXPECT_GT(turn, 0.5f) << "a left turn is a positive heading change";
  EXPECT_NEAR(turn_m, -turn, 1e-3f);
  const ContactAnalysis a = AnalyzeContacts(clip), b = AnalyzeContacts(m);
  ASSERT_EQ(a.contact.size(), b.contact.size());
  const int swap[kFootSlotCount] = {kRightAnkleSlot, kRightToeSlot, kLeftAnkleSlot, kLeftToeSlot};
  int differ = 0, contacts = 0;
  for (int f = 0; f < clip.FrameCount(); ++f)
    for (int s = 0; s < kFootSlotCount; ++s) {
      differ += a.contact[f * 4 + s] != b.contact[f * 4 + swap[s]];
      contacts += a.contact[f * 4 + s];
    }
  EXPECT_GT(contacts, clip.FrameCount());
  EXPECT_LE(differ, 2) << "of " << clip.FrameCount() * 4 << " flags";
  EXPECT_NEAR(b.stats.mean_sliding_cm_s, a.stats.mean_sliding_cm_s, 0.05f);
  EXPECT_EQ(b.stats.contact_frames_left, a.stats.contact_frames_right);
  std::printf("turn %.1f deg -> %.1f deg, %d contact flags, %d differ, sliding %.2f -> %.2f cm/s\n", turn * 57.3f,
              turn_m * 57.3f, contacts, differ, a.stats.mean_sliding_cm_s, b.stats.mean_sliding_cm_s);
}
