// Filmstrips: when a motion counts as in place, and the rows of several clips.
#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "renderer/clip_view.h"

using namespace ainb;

namespace {
motion::Clip Standing() {  // the walk's legs, its root held still
  const motion::Clip walk = motion::MakeBuiltinWalk();
  motion::ClipData d = walk.Data();
  for (auto& p : d.root_translation_m) p = glm::vec3(0.2f, p.y, -0.4f);
  return motion::Clip::Create(std::move(d));
}
}  // namespace

TEST(Filmstrip, InPlaceFromThePathsLengthNotItsBox) {
  const motion::Clip walk = motion::MakeBuiltinWalk();  // about 7 m with a 90-degree turn
  const auto pc = renderer::PreparedClip::Make(walk);
  EXPECT_GT(renderer::FilmstripPathLengthM(walk, 5), 5.0f);
  // Many crowded poses (0.2 m apart) of a long walk: not in place.
  EXPECT_EQ(renderer::AutoFilmstripSpread(pc, 5), 0.0f);
  EXPECT_EQ(renderer::AutoFilmstripSpread(pc, 20), 0.0f);
  const motion::Clip still = Standing();
  const auto ps = renderer::PreparedClip::Make(still);
  EXPECT_LT(renderer::FilmstripPathLengthM(still, 10), 0.01f);
  EXPECT_EQ(renderer::AutoFilmstripSpread(ps, 10), 0.55f);
  EXPECT_TRUE(renderer::FilmstripInPlace(still, 10));
  EXPECT_FALSE(renderer::FilmstripInPlace(walk, 5));
}

TEST(Filmstrip, SeveralClipsLieInRowsThatDoNotOverlap) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const std::vector<const motion::Clip*> three = {&walk, &walk, &walk};
  const std::vector<glm::vec3> rows = renderer::FilmstripRowOffsets(three, 10);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], glm::vec3(0.0f));
  // Across the path (first root to last), apart by more than the path's own width.
  const glm::vec3 d = walk.RootTranslation(walk.FrameCount() - 1) - walk.RootTranslation(0);
  const glm::vec3 across = glm::normalize(rows[1]);
  EXPECT_NEAR(glm::dot(across, glm::normalize(glm::vec3(d.x, 0.0f, d.z))), 0.0f, 1e-4f);
  float lo = 1e9f, hi = -1e9f;
  for (int f = 0; f < walk.FrameCount(); ++f) {
    lo = std::min(lo, glm::dot(walk.RootTranslation(f), across));
    hi = std::max(hi, glm::dot(walk.RootTranslation(f), across));
  }
  EXPECT_NEAR(glm::length(rows[1]), hi - lo + 1.0f, 1e-4f);
  EXPECT_NEAR(glm::length(rows[2] - rows[1]), glm::length(rows[1]), 1e-4f);
  EXPECT_EQ(rows[1].y, 0.0f);
  // In place (poses spread to the right): rows one behind the other instead.
  const motion::Clip still = Standing();
  const std::vector<glm::vec3> in_place = renderer::FilmstripRowOffsets({&still, &still}, 10);
  EXPECT_GE(glm::length(in_place[1]), 1.0f);
  EXPECT_EQ(renderer::FilmstripRowOffsets({&walk}, 10), std::vector<glm::vec3>{glm::vec3(0.0f)});
}
