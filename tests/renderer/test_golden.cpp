// Golden-image tests on the OSMesa surface: renders compared with explicit
// max/mean pixel tolerances; on failure the actual image and a diff image
// are saved and the command to regenerate the goldens is printed.
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include "motion/builtin_clip.h"
#include "motion/kinematics.h"
#include "renderer/render_job.h"
#include "renderer/surface.h"
#include "test_support.h"

using namespace ainb;
namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 480, kHeight = 320;
// Per-channel difference allowed anywhere, and on average over the image.
// llvmpipe on the same Mesa gives identical images; the slack covers other
// Mesa versions' rasterisation and blending rounding.
constexpr int kMaxChannelDelta = 96;
constexpr double kMeanChannelDelta = 0.6;

renderer::OffscreenRenderer& Renderer() {
  static renderer::OffscreenRenderer r(kWidth, kHeight, "", 4);  // as `ainb render` stills
  return r;
}

const char* kRegenerate = "AINB_UPDATE_GOLDENS=1 ctest --test-dir build -R Golden   (or: bash scripts/update_goldens.sh)";

void CompareWithGolden(const std::string& name, const std::vector<uint8_t>& actual) {
  const fs::path golden = fs::path(AINB_SOURCE_DIR) / "tests/renderer/goldens" / (name + ".png");
  if (std::getenv("AINB_UPDATE_GOLDENS")) {
    renderer::WritePng(golden.string(), kWidth, kHeight, actual);
    std::printf("updated golden %s\n", golden.c_str());
    return;
  }
  const fs::path out_dir = fs::path(AINB_BINARY_DIR) / "test-scratch/golden";
  fs::create_directories(out_dir);
  const std::string actual_path = (out_dir / (name + ".actual.png")).string();
  int w = 0, h = 0, c = 0;
  unsigned char* g = stbi_load(golden.c_str(), &w, &h, &c, 4);
  if (!g) {
    renderer::WritePng(actual_path, kWidth, kHeight, actual);
    FAIL() << "golden " << golden << " is missing; actual saved to " << actual_path << "\nto create it: " << kRegenerate;
  }
  ASSERT_EQ(w, kWidth);
  ASSERT_EQ(h, kHeight);
  std::vector<uint8_t> diff(actual.size());
  int max_delta = 0;
  double sum = 0.0;
  for (size_t i = 0; i < actual.size(); ++i) {
    const int d = std::abs(static_cast<int>(actual[i]) - static_cast<int>(g[i]));
    max_delta = std::max(max_delta, d);
    sum += d;
    diff[i] = (i % 4 == 3) ? 255 : static_cast<uint8_t>(std::min(255, d * 4));
  }
  stbi_image_free(g);
  const double mean = sum / actual.size();
  if (max_delta > kMaxChannelDelta || mean > kMeanChannelDelta) {
    const std::string diff_path = (out_dir / (name + ".diff.png")).string();
    renderer::WritePng(actual_path, kWidth, kHeight, actual);
    renderer::WritePng(diff_path, kWidth, kHeight, diff);
    ADD_FAILURE() << "image '" << name << "' differs from its golden: max channel delta " << max_delta << " (limit "
                  << kMaxChannelDelta << "), mean " << mean << " (limit " << kMeanChannelDelta << ")\n  actual: "
                  << actual_path << "\n  diff:   " << diff_path << "\n  reproduce: ctest --test-dir build -R 'Golden.*"
                  << name << "' --output-on-failure\n  if the change is intended: " << kRegenerate;
  }
}

renderer::RenderRequest Request(const motion::Clip& clip, std::vector<renderer::ClipSegment> segments = {}) {
  renderer::RenderRequest r;
  r.width = kWidth;
  r.height = kHeight;
  r.clips.push_back({&clip, std::move(segments), glm::vec3(0.0f), 1.0f});
  return r;
}

motion::Clip RestPose() {
  motion::ClipData d;
  d.skeleton = motion::CanonicalSkeleton();
  d.root_translation_m = {d.skeleton.rest_offsets_m[0]};
  d.local_rotations.assign(motion::kCanonicalJointCount, glm::quat(1, 0, 0, 0));
  return motion::Clip::Create(d);
}

// The built-in walk with its root pushed 60% further each frame: the feet
// skate on the ground.
motion::Clip SlidingWalk() {
  motion::ClipData d = motion::MakeBuiltinWalk().Data();
  for (glm::vec3& t : d.root_translation_m) {
    t.x *= 1.6f;
    t.z *= 1.6f;
  }
  return motion::Clip::Create(d);
}

}  // namespace

TEST(Golden, BodyAtRest) {
  const motion::Clip rest = RestPose();
  auto req = Request(rest);
  req.frame = 0;
  CompareWithGolden("body_rest", Renderer().Render(req));
}

TEST(Golden, WalkingFrameWithOverlays) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  auto req = Request(walk, {{renderer::SegmentKind::kHistory, 0, 60}, {renderer::SegmentKind::kTransition, 60, 60},
                            {renderer::SegmentKind::kTarget, 120, 61}});
  req.frame = 75;
  req.overlays = renderer::ParseOverlays("contacts,slide,trajectory,skeleton");
  CompareWithGolden("walk_overlays", Renderer().Render(req));
}

TEST(Golden, Filmstrip) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  auto req = Request(walk);
  req.filmstrip_every = 20;
  req.overlays = renderer::ParseOverlays("trajectory");
  CompareWithGolden("filmstrip", Renderer().Render(req));
}

TEST(Golden, SlidingFootprints) {
  const motion::Clip sliding = SlidingWalk();
  auto req = Request(sliding);
  req.frame = 90;
  req.overlays = renderer::ParseOverlays("slide");
  CompareWithGolden("sliding_footprints", Renderer().Render(req));
}

TEST(Golden, RendersAreIdenticalBetweenRuns) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  auto req = Request(walk);
  req.frame = 33;
  req.overlays = renderer::ParseOverlays("all");
  req.overlays.ghost_count = 3;
  const auto a = Renderer().Render(req);
  const auto b = Renderer().Render(req);
  EXPECT_EQ(a, b);
  // And a different frame is a different image (the test can fail).
  req.frame = 34;
  EXPECT_NE(Renderer().Render(req), a);
}

TEST(Golden, WalkingFrameWithOnionGhosts) {
  // Translucent ghosts use the light body; shadows of several figures overlap.
  const motion::Clip walk = motion::MakeBuiltinWalk();
  auto req = Request(walk);
  req.frame = 60;
  req.overlays = renderer::ParseOverlays("contacts");
  req.overlays.ghost_count = 3;
  CompareWithGolden("walk_ghosts", Renderer().Render(req));
}

TEST(Render, UiOccludersAreLeftUnshadedAndTheRestUnchanged) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  auto req = Request(walk);
  req.frame = 40;
  req.legend = false;
  req.overlays = renderer::ParseOverlays("contacts,slide");
  const auto open = Renderer().Render(req);
  const int covered_w = kWidth / 2;
  req.ui_occluders_px = {{0.0f, 0.0f, static_cast<float>(covered_w), static_cast<float>(kHeight)}};
  const auto covered = Renderer().Render(req);
  auto px = [](const std::vector<uint8_t>& img, int x, int y) {
    const size_t i = (static_cast<size_t>(y) * kWidth + x) * 4;
    return std::array<uint8_t, 4>{img[i], img[i + 1], img[i + 2], img[i + 3]};
  };
  int varied = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      if (x < covered_w) {
        ASSERT_EQ(px(covered, x, y), px(covered, 0, 0)) << "shaded under the occluder at " << x << "," << y;
        varied += px(open, x, y) != px(open, 0, 0);
      } else {
        ASSERT_EQ(px(covered, x, y), px(open, x, y)) << "changed outside the occluder at " << x << "," << y;
      }
    }
  EXPECT_GT(varied, kWidth * kHeight / 8);  // the open render does draw the ground and body there
}
