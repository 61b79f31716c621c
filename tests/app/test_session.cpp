// Studio sessions (JSON round trip, validation, recent files) and scripts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <cstdlib>
#include <filesystem>

#include "app/studio/script.h"
#include "app/studio/session.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "test_support.h"

using namespace ainb::studio;

namespace {
std::string ErrorOf(const std::string& json) {
  try {
    SessionFromJson(json, "s.json");
  } catch (const ainb::motion::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Session, RoundTripsEveryField) {
  StudioSession s;
  s.history_path = "clips/walk.bvh";
  s.history_end_frame = 77;
  s.history_frames = 20;
  s.action = "kick";
  s.gait = "Jog";
  s.samples = 7;
  s.seed = 123456789012ull;
  s.diffusion_steps = 200;
  s.ddim_eta = 0.25f;
  s.placement.random_turn = true;
  s.placement.turn_deg = -135.0f;
  s.placement.auto_distance = false;
  s.placement.distance_m = 2.5f;
  s.use_sampler = false;
  s.foot_lock = false;
  s.transition_seed = 9;
  s.transition_gait = "Step";
  s.chain = {{"bow", "Walk", 42, 3, {false, 70.0f, false, 3.25f}, 77, "Run"}, {"kick", "Jog", 43, 0}};
  s.has_prediction = true;
  s.chosen_sample = 6;
  s.show_all_samples = true;
  s.compare = "inertialization";
  const StudioSession r = SessionFromJson(SessionToJson(s), "mem");
  EXPECT_EQ(SessionToJson(r), SessionToJson(s));
  EXPECT_EQ(r.seed, 123456789012ull);
  ASSERT_EQ(r.chain.size(), 2u);
  EXPECT_EQ(r.chain[0].from_sample, 3);
  // Each chained stage keeps its own placement and regenerated transitions.
  EXPECT_FLOAT_EQ(r.chain[0].placement.turn_deg, 70.0f);
  EXPECT_FALSE(r.chain[0].placement.auto_distance);
  EXPECT_FLOAT_EQ(r.chain[0].placement.distance_m, 3.25f);
  EXPECT_EQ(r.chain[0].transition_seed, 77u);
  EXPECT_EQ(r.chain[0].transition_gait, "Run");
  EXPECT_TRUE(r.chain[1].placement.auto_distance);
  EXPECT_EQ(r.chain[1].transition_seed, 0u);
  EXPECT_FLOAT_EQ(r.LastPlacement().distance_m, r.chain[1].placement.distance_m);
  EXPECT_EQ(r.LastGait(), "Jog");
  // A file from before stages kept their own placement: its stages were
  // placed as the session's settings said, and reopen so.
  const StudioSession old = SessionFromJson(
      "{\"format\": \"ainb-studio-session\", \"turn_deg\": 30, \"auto_distance\": false, \"distance_m\": 2,"
      " \"chain\": [{\"action\": \"bow\", \"seed\": 5}]}",
      "old.json");
  ASSERT_EQ(old.chain.size(), 1u);
  EXPECT_FLOAT_EQ(old.chain[0].placement.turn_deg, 30.0f);
  EXPECT_FALSE(old.chain[0].placement.auto_distance);
  EXPECT_FLOAT_EQ(old.chain[0].placement.distance_m, 2.0f);
  EXPECT_FALSE(r.foot_lock);
  EXPECT_FLOAT_EQ(r.ddim_eta, 0.25f);
  EXPECT_TRUE(SessionFromJson("{\"format\": \"ainb-studio-session\"}", "mem").foot_lock);  // on by default
  // A file from before the steps' noise reopens deterministic, as it was
  // sampled; a new session starts with today's default.
  EXPECT_FLOAT_EQ(SessionFromJson("{\"format\": \"ainb-studio-session\"}", "mem").ddim_eta, kEtaOfSessionsBeforeNoise);
  EXPECT_FLOAT_EQ(SessionFromJson(SessionToJson(StudioSession{}), "mem").ddim_eta, StudioSession{}.ddim_eta);
  EXPECT_NE(StudioSession{}.ddim_eta, kEtaOfSessionsBeforeNoise);
}

TEST(Session, ErrorsNameTheFileAndTheProblem) {
  EXPECT_NE(ErrorOf("{not json").find("s.json: not valid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"samples\": 3}").find("not an AinB Studio session"), std::string::npos);
  const std::string head = "{\"format\": \"ainb-studio-session\", ";
  EXPECT_NE(ErrorOf(head + "\"samples\": \"many\"}").find("'samples' has the wrong type"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"samples\": 0}").find("'samples' must be 1..32"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"gait\": \"Crawl\"}").find("Walk, Jog, Run or Step"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"turn_deg\": 400}").find("'turn_deg'"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"chain\": [{\"action\": \"bow\", \"distance_m\": -1}]}").find("'chain distance_m' must be 0..20"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"chain\": [{\"action\": \"bow\", \"transition_gait\": \"Hop\"}]}").find("chain transition_gait"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"ddim_eta\": 1.5}").find("'ddim_eta' must be 0..1"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"compare\": \"cubic\"}").find("'compare'"), std::string::npos);
  EXPECT_NE(ErrorOf(head + "\"chosen_sample\": 5, \"samples\": 5}").find("'chosen_sample'"), std::string::npos);
  EXPECT_EQ(ErrorOf(head + "\"version\": 1}"), "");  // defaults fill the rest
  EXPECT_NE(ErrorOf(head + "\"guidance\": null}").find("'guidance'"), std::string::npos);
}

// One range per setting, the same for the UI, scripts and sessions: a value
// outside it (NaN included) is never written, so every saved session reopens.
TEST(Session, RangesAreOneAndNonFiniteValuesAreNeverSaved) {
  EXPECT_EQ(kSamplesRange.Text(), "1..32");
  EXPECT_EQ(kGuidanceRange.Text(), "0..10");
  EXPECT_FALSE(kGuidanceRange.Contains(std::nanf("")));
  EXPECT_FALSE(kTurnRange.Contains(std::numeric_limits<float>::infinity()));
  StudioSession s;
  s.guidance = std::nanf("");
  EXPECT_THROW(SessionToJson(s), ainb::motion::Error);
  s.guidance = kGuidanceRange.hi;
  s.samples = kSamplesRange.hi;
  s.placement.distance_m = kDistanceRange.hi;
  s.history_frames = kHistoryFramesRange.hi;
  const StudioSession back = SessionFromJson(SessionToJson(s), "edge.json");
  EXPECT_EQ(back.samples, kSamplesRange.hi);
  EXPECT_FLOAT_EQ(back.placement.distance_m, kDistanceRange.hi);
  s.chain = {{"bow", "Walk", 1, 0, {false, std::nanf(""), true, 1.0f}}};
  EXPECT_THROW(SessionToJson(s), ainb::motion::Error);  // a stage's placement too
  s.chain.clear();
  s.samples = kSamplesRange.hi + 1;
  EXPECT_THROW(SessionToJson(s), ainb::motion::Error);
}

TEST(Session, SaveIsAtomicAndLoadReadsIt) {
  const std::string dir = ainb::test::ScratchDir("session");
  StudioSession s;
  s.action = "bow";
  SaveSession(dir + "/a.json", s);
  EXPECT_EQ(LoadSession(dir + "/a.json").action, "bow");
  EXPECT_THROW(SaveSession(dir + "/missing-dir/a.json", s), ainb::motion::Error);
  EXPECT_FALSE(std::filesystem::exists(dir + "/missing-dir"));
  EXPECT_THROW(LoadSession(dir + "/none.json"), ainb::motion::Error);
}

TEST(Session, RecentFilesMostRecentFirstAndBounded) {
  const std::string dir = ainb::test::ScratchDir("state");
  setenv("AINB_STATE_DIR", dir.c_str(), 1);
  EXPECT_EQ(StateDir(), dir);
  EXPECT_EQ(AutosavePath(), dir + "/autosave.json");
  EXPECT_TRUE(LoadRecentFiles().empty());
  for (int i = 0; i < kMaxRecent + 3; ++i) AddRecentFile(dir + "/clip" + std::to_string(i) + ".bvh");
  AddRecentFile(dir + "/clip5.bvh");  // again: moves to the front
  AddRecentFile("builtin");           // not a file: ignored
  const auto r = LoadRecentFiles();
  ASSERT_EQ(static_cast<int>(r.size()), kMaxRecent);
  EXPECT_EQ(r[0], dir + "/clip5.bvh");
  EXPECT_EQ(r[1], dir + "/clip" + std::to_string(kMaxRecent + 2) + ".bvh");
  ainb::motion::WriteFileAtomic(dir + "/recent.json", "garbage");
  EXPECT_TRUE(LoadRecentFiles().empty());  // a damaged file starts afresh
  unsetenv("AINB_STATE_DIR");
}

TEST(Script, ParsesCommandsCommentsAndArguments) {
  const auto s = ParseScript("# smoke\nload builtin\n\nset samples 3  # three\npredict\nwait\nexport_glb out.glb segments\n", "t.txt");
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].verb, "load");
  EXPECT_EQ(s[0].args[0], "builtin");
  EXPECT_EQ(s[1].line, 4);
  EXPECT_EQ(s[1].args.size(), 2u);
  EXPECT_EQ(s[4].args[1], "segments");
}

TEST(Script, ErrorsNameFileAndLine) {
  try {
    ParseScript("load builtin\nfly away\n", "t.txt");
    FAIL();
  } catch (const ainb::motion::Error& e) {
    EXPECT_STREQ(e.what(), "t.txt:2: unknown command 'fly'");
  }
  try {
    ParseScript("seek\n", "t.txt");
    FAIL();
  } catch (const ainb::motion::Error& e) {
    EXPECT_STREQ(e.what(), "t.txt:1: 'seek' takes 1 argument(s), got 0");
  }
  EXPECT_THROW(ReadScriptFile("/nonexistent/script.txt"), ainb::motion::Error);
}

// The autosave survives until its restore prompt is answered.
TEST(Session, AutosaveKeptUntilTheRestoreIsAnswered) {
  const AutosavePolicy offered{true}, answered{false};
  EXPECT_FALSE(offered.MayWrite()) << "edits while the prompt shows must not overwrite the crashed session";
  EXPECT_FALSE(offered.MayRemoveOnExit(true)) << "quitting without answering keeps it";
  EXPECT_TRUE(answered.MayWrite());
  EXPECT_TRUE(answered.MayRemoveOnExit(true));
  EXPECT_FALSE(answered.MayRemoveOnExit(false)) << "a crash or failed run keeps it";
}
