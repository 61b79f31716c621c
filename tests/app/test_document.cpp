// StudioDocument without jobs: loading, "now", settings and their ranges,
// selection and compare refused without a prediction, exports of the source.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "app/studio/document.h"
#include "motion/error.h"
#include "motion/placement.h"
#include "test_support.h"

using namespace ainb::studio;
using ainb::motion::Error;

namespace {
class DocumentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ainb::test::ScratchDir("fixture");
    setenv("AINB_STATE_DIR", (dir_ + "/state").c_str(), 1);  // recent files stay in the scratch folder
  }
  void TearDown() override { unsetenv("AINB_STATE_DIR"); }
  std::string ErrorOfSet(StudioDocument& doc, const std::string& key, const std::string& value) {
    try {
      doc.Set(key, value);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};
}  // namespace

TEST_F(DocumentTest, StartsOnTheBuiltinWalkUnchanged) {
  StudioDocument doc;
  EXPECT_EQ(doc.SourceName(), "built-in walk");
  EXPECT_GT(doc.Source().FrameCount(), 100);
  EXPECT_FALSE(doc.HasPrediction());
  EXPECT_FALSE(doc.Dirty());
  EXPECT_EQ(&doc.Displayed(), &doc.Source());
  EXPECT_FALSE(doc.CanPlaceTarget());
}

TEST_F(DocumentTest, BadFileKeepsTheLoadedClip) {
  StudioDocument doc;
  const int frames = doc.Source().FrameCount();
  const std::string bad = dir_ + "/broken.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n";
  EXPECT_THROW(doc.LoadSource(bad), Error);
  EXPECT_THROW(doc.LoadSource(dir_ + "/missing.bvh"), Error);
  EXPECT_EQ(doc.SourceName(), "built-in walk");
  EXPECT_EQ(doc.Source().FrameCount(), frames);
  EXPECT_EQ(doc.Session().history_path, "builtin");
}

TEST_F(DocumentTest, NowAndHistoryWindow) {
  StudioDocument doc;
  const int n = doc.Source().FrameCount();
  EXPECT_EQ(doc.HistoryRange(), std::make_pair(n - 30, 30));  // default: 30 frames up to the last one
  doc.SetNow(100);
  EXPECT_EQ(doc.HistoryRange(), std::make_pair(71, 30));
  EXPECT_TRUE(doc.Dirty());
  doc.SetNow(2);  // at least 5 frames of history
  EXPECT_EQ(doc.HistoryRange(), std::make_pair(0, 5));
  EXPECT_EQ(doc.HistoryClip().FrameCount(), 5);
  doc.Set("history", "200");
  doc.SetNow(50);
  EXPECT_EQ(doc.HistoryRange(), std::make_pair(0, 51));  // not more than there is
}

// The ranges are the ones the UI, scripts and sessions share (session.h);
// a change to one of them must be a decision, so the test names them.
TEST_F(DocumentTest, EverySettingsRangeIsEnforced) {
  StudioDocument doc;
  struct Case {
    const char* key;
    const char* lo;
    const char* hi;
    const char* below;
    const char* above;
    const char* range;
  };
  const Case cases[] = {{"samples", "1", "32", "0", "33", "1..32"},
                        {"steps", "1", "1000", "0", "1001", "1..1000"},
                        {"eta", "0", "1", "-0.1", "1.1", "0..1"},
                        {"history", "5", "1800", "4", "1801", "5..1800"},
                        {"guidance", "0", "10", "-0.5", "10.5", "0..10"},
                        {"turn", "-180", "180", "-180.5", "180.5", "-180..180"},
                        {"distance", "0", "20", "-0.1", "20.1", "0..20"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    EXPECT_EQ(ErrorOfSet(doc, c.key, c.lo), "");
    EXPECT_EQ(ErrorOfSet(doc, c.key, c.hi), "");
    const StudioSession before = doc.Session();
    EXPECT_EQ(ErrorOfSet(doc, c.key, c.below), std::string(c.key) + " must be " + c.range + " (got '" + c.below + "')");
    EXPECT_EQ(ErrorOfSet(doc, c.key, c.above), std::string(c.key) + " must be " + c.range + " (got '" + c.above + "')");
    EXPECT_EQ(SessionToJson(doc.Session()), SessionToJson(before));  // a refused value changes nothing
    EXPECT_NE(ErrorOfSet(doc, c.key, "3x"), "");
    EXPECT_NE(ErrorOfSet(doc, c.key, "nan"), "");
  }
  EXPECT_NE(ErrorOfSet(doc, "samples", "2.5"), "");
  EXPECT_EQ(ErrorOfSet(doc, "gait", "Hop"), "unknown gait 'Hop' (valid: Walk, Jog, Run, Step)");
  EXPECT_EQ(ErrorOfSet(doc, "foot_lock", "yes"), "foot_lock is on or off (got 'yes')");
  EXPECT_EQ(ErrorOfSet(doc, "colour", "red"), "unknown setting 'colour'");
  doc.Set("turn", "random");
  EXPECT_TRUE(doc.Session().placement.random_turn);
  doc.Set("turn", "45");
  EXPECT_FALSE(doc.Session().placement.random_turn);
  EXPECT_FLOAT_EQ(doc.Session().placement.turn_deg, 45.0f);
  doc.Set("distance", "auto");
  EXPECT_TRUE(doc.Session().placement.auto_distance);
  doc.Set("guidance", "auto");
  EXPECT_TRUE(doc.Session().auto_guidance);
  // What the document accepts, the session file keeps and reads back.
  doc.Set("samples", "32");
  doc.Set("guidance", "10");
  doc.Set("distance", "20");
  EXPECT_EQ(SessionToJson(SessionFromJson(SessionToJson(doc.Session()), "s.json")), SessionToJson(doc.Session()));
}

TEST_F(DocumentTest, SelectionAndPlacementNeedAPrediction) {
  StudioDocument doc;
  EXPECT_THROW(doc.Select(0), Error);
  EXPECT_THROW(doc.SetCompare("cubic"), Error);
  doc.SetCompare("inertialization");  // remembered for the next prediction
  EXPECT_EQ(doc.Session().compare, "inertialization");
  EXPECT_EQ(doc.Compare().prepared, nullptr);
  // Before predicting, a ground point only sets the placement.
  const auto [first, count] = doc.HistoryRange();
  const glm::vec3 p = doc.Source().RootTranslation(first + count - 1);
  const glm::vec3 ahead = doc.PlacementPreview(40).position;  // auto distance, no turn
  // From the history's speed over its last frames to the gait's (Walk),
  // standing in for the target's, not known yet.
  const int last = first + count - 1;
  const float from = ainb::motion::HistoryEndSpeedMS(doc.Source(), last, first);
  EXPECT_NEAR(glm::length(glm::vec2(ahead.x - p.x, ahead.z - p.z)), std::max((from + 1.2f) / 2.0f, 0.4f) * 41.0f / 30.0f, 1e-4f);
  EXPECT_TRUE(doc.PlaceTargetAt(ahead));
  EXPECT_NEAR(doc.Session().placement.turn_deg, 0.0f, 0.05f);
  EXPECT_FALSE(doc.Session().placement.auto_distance);
  EXPECT_FALSE(doc.PlaceTargetAt(ahead));  // the same point: nothing changes
  const glm::vec3 start = doc.PlacementPreview(40).position;
  EXPECT_NEAR(start.x, ahead.x, 1e-4f);
  EXPECT_NEAR(start.z, ahead.z, 1e-4f);
}

TEST_F(DocumentTest, ExportsTheSourceBeforePredicting) {
  StudioDocument doc;
  ainb::renderer::BodyLibrary bodies;
  doc.ExportBvh(dir_ + "/source.bvh");
  doc.ExportGlb(dir_ + "/source.glb", false, bodies);
  EXPECT_GT(std::filesystem::file_size(dir_ + "/source.bvh"), 1000u);
  EXPECT_GT(std::filesystem::file_size(dir_ + "/source.glb"), 1000u);
  EXPECT_THROW(doc.ExportBvh(dir_ + "/no/such/folder/x.bvh"), Error);
}
