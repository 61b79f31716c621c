// ScriptRunner over a document and jobs with a fake predictor and a fake
// host: commands run in order, waits, the live `place`, and errors that name
// the script's line.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "app/studio/script_runner.h"
#include "fake_predictor.h"
#include "motion/error.h"
#include "test_support.h"

using namespace ainb::studio;

namespace {

struct FakeHost : ScriptHost {
  std::vector<std::string> screenshots, filmstrips;
  ainb::renderer::BodyLibrary bodies;
  void Screenshot(const std::string& path) override { screenshots.push_back(path); }
  void Filmstrip(const std::string& path) override { filmstrips.push_back(path); }
  ainb::renderer::BodyLibrary& Bodies() override { return bodies; }
};

struct StudioRun {
  StudioDocument doc;
  PredictionJobs jobs{std::make_unique<ainb::test::FakePredictor>(), "fake", /*low_priority=*/false};
  FakeHost host;
  int frames = 0;
  // Runs the script as the studio does, one Step per frame; "" when it
  // finished, else the error.
  std::string Script(const std::string& text) {
    ScriptRunner runner("s.txt", ParseScript(text, "s.txt"), doc, jobs, host);
    try {
      for (frames = 0; frames < 20000; ++frames) {
        jobs.Poll(doc);
        if (!runner.Step() || runner.QuitRequested()) return "";
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      return "script did not finish";
    } catch (const ainb::motion::Error& e) {
      return e.what();
    }
  }
};

class ScriptRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ainb::test::ScratchDir("fixture");
    setenv("AINB_STATE_DIR", (dir_ + "/state").c_str(), 1);
  }
  void TearDown() override { unsetenv("AINB_STATE_DIR"); }
  std::string dir_;
};

}  // namespace

TEST_F(ScriptRunnerTest, PredictsPlacesAndExports) {
  StudioRun r;
  const std::string script = "set samples 2\nset action bow\nset turn 30\npredict\nwait\nexpect_samples 2\nexpect_state done\n"
                             "place 0.5 1.5\nplace 0.6 1.6\nwait\nselect 1\ncompare interp\nscreenshot " + dir_ + "/a.png\n"
                             "frames 3\nfilmstrip " + dir_ + "/f.png\nexport_bvh " + dir_ + "/a.bvh\nsave " + dir_ + "/s.json\n"
                             "set turn -20\nwait\nsave " + dir_ + "/t.json\n";  // as the Turn control: a live move
  EXPECT_EQ(r.Script(script), "");
  EXPECT_EQ(r.doc.Session().action, "bow");
  EXPECT_EQ(r.doc.Chosen(), 1);
  EXPECT_EQ(r.jobs.Started(JobOutput::Kind::kPredict), 1);
  EXPECT_EQ(r.jobs.Started(JobOutput::Kind::kPlaceTarget), 3);
  EXPECT_FLOAT_EQ(LoadSession(dir_ + "/t.json").placement.turn_deg, -20.0f);
  EXPECT_NEAR(r.doc.RawPrediction().samples[0].turn_deg, -20.0f, 1e-4f);
  EXPECT_EQ(r.host.screenshots, std::vector<std::string>{dir_ + "/a.png"});
  EXPECT_EQ(r.host.filmstrips.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/a.bvh"));
  EXPECT_EQ(LoadSession(dir_ + "/s.json").compare, "interp");
  EXPECT_FALSE(LoadSession(dir_ + "/s.json").placement.auto_distance);  // the placed distance is kept
}

TEST_F(ScriptRunnerTest, ErrorsNameTheLine) {
  StudioRun r;
  EXPECT_EQ(r.Script("set samples 2\nset samples 99\n"), "s.txt:2: samples must be 1..32 (got '99')");
  EXPECT_EQ(r.Script("set action dance\n"), "s.txt:1: the model has no action 'dance'");
  EXPECT_EQ(r.Script("select 0\n"), "s.txt:1: no prediction to select from");
  EXPECT_EQ(r.Script("seek 3x\n"), "s.txt:1: 'seek' expects a number, got '3x'");
  EXPECT_EQ(r.Script("load " + dir_ + "/missing.bvh\n").rfind("s.txt:1: ", 0), 0u);
  EXPECT_EQ(r.Script("predict\nwait\nexpect_samples 4\n"), "s.txt:3: expected 4 samples, have 2");
}

TEST_F(ScriptRunnerTest, AFailedJobStopsTheScriptUnlessExpected) {
  StudioRun r;
  r.doc.EditSession().action = "dance";  // unknown to the model: the job fails
  const std::string e = r.Script("predict\nwait\nexport_bvh " + dir_ + "/x.bvh\n");
  EXPECT_EQ(e.rfind("s.txt:3: the last job failed: unknown action 'dance'", 0), 0u) << e;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/x.bvh"));
  r.jobs.ClearFailure();  // the first script ended on it
  EXPECT_EQ(r.Script("predict\nwait\nexpect_state failed\nset action kick\npredict\nwait\nexpect_state done\n"), "");
}
