// Contact heights from the clip's own planted feet (motion/contact_heights.h).
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/contact_heights.h"
#include "motion/kinematics.h"
#include "motion/retarget.h"
#include "test_support.h"

using namespace ainb::motion;

namespace {
bool SameHeights(const ContactParams& a, const ContactParams& b) {
  return a.toe_height_threshold_m == b.toe_height_threshold_m && a.ankle_height_threshold_m == b.ankle_height_threshold_m &&
         a.skate_height_threshold_m == b.skate_height_threshold_m;
}
}  // namespace

// A walk whose foot joints stand 7 cm higher (another library's skeleton
// or floor) reads as it did once the heights follow it; with the fixed
// heights it loses its contacts.
TEST(ContactHeights, ARaisedWalkReadsLikeTheOriginal) {
  const Clip walk = MakeBuiltinWalk();
  EXPECT_TRUE(SameHeights(ContactParamsForClip(walk), ContactParams{})) << "the built-in walk is the reference";
  const Clip raised = TransformClip(walk, 0.0f, glm::vec3(0.0f, 0.07f, 0.0f));
  const ContactParams p = ContactParamsForClip(raised);
  const std::vector<glm::vec3> pos = GlobalPositions(raised);
  const PlantedHeights h = EstimatePlantedHeights(Span<const glm::vec3>(pos), raised.FrameCount());
  EXPECT_NEAR(h.toe_m, 0.04f + 0.07f, 0.005f);
  EXPECT_NEAR(p.toe_height_threshold_m - ContactParams{}.toe_height_threshold_m, h.toe_m - kReferencePlantedToeM, 1e-6f);
  EXPECT_NEAR(p.ankle_height_threshold_m - ContactParams{}.ankle_height_threshold_m, h.ankle_m - kReferencePlantedAnkleM, 1e-6f);
  EXPECT_NEAR(p.skate_height_threshold_m - ContactParams{}.skate_height_threshold_m, h.toe_m - kReferencePlantedToeM, 1e-6f);
  const SlidingStats base = AnalyzeContacts(walk).stats, fixed = AnalyzeContacts(raised).stats,
                     adapted = AnalyzeContacts(raised, p).stats;
  EXPECT_LT(fixed.contact_frames_left, base.contact_frames_left / 2) << "fixed heights lose the raised walk's contacts";
  EXPECT_NEAR(adapted.contact_frames_left, base.contact_frames_left, 0.1 * base.contact_frames_left);
  EXPECT_NEAR(adapted.contact_frames_right, base.contact_frames_right, 0.1 * base.contact_frames_right);
  EXPECT_NEAR(adapted.skating_ratio, base.skating_ratio, 0.02);
  // Half a tolerance off keeps the defaults exactly.
  PlantedHeights near;
  near.toe_m += 0.5f * kPlantedHeightToleranceM;
  EXPECT_TRUE(SameHeights(ContactParamsFor(near), ContactParams{}));
}

// The shared mocap is the reference: every clip keeps the default heights,
// so its figures (and the evaluation's) do not move.
TEST(ContactHeights, EverySharedClipKeepsTheDefaults) {
  AINB_REQUIRE_SHARED_DATA(root);
  int clips = 0, moved = 0;
  std::string example;
  for (const auto& ds : std::filesystem::directory_iterator(root)) {
    if (!std::filesystem::is_directory(ds.path() / "data")) continue;
    for (const auto& f : std::filesystem::directory_iterator(ds.path() / "data")) {
      if (f.path().extension() != ".bvh") continue;
      const RawClip raw = ReadBvhFile(f.path().string());
      const Clip c = Retarget(raw, ResolveJointMap(raw)).clip;
      ++clips;
      if (!SameHeights(ContactParamsForClip(c), ContactParams{})) {
        ++moved;
        const std::vector<glm::vec3> pos = GlobalPositions(c);
        const PlantedHeights h = EstimatePlantedHeights(Span<const glm::vec3>(pos), c.FrameCount());
        example = f.path().filename().string() + " (toe " + std::to_string(h.toe_m) + " m, ankle " + std::to_string(h.ankle_m) + " m)";
      }
    }
  }
  EXPECT_GT(clips, 800);
  EXPECT_EQ(moved, 0) << moved << " shared clips would move their heights, e.g. " << example;
}
