// PredictionJobs over a StudioDocument with a fake predictor: predict,
// select, compare, foot lock, retransition, chain, superseded and stale
// jobs, failures, save/reopen, autosave restore, and a live target drag.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <cstdlib>
#include <thread>

#include "app/studio/prediction_jobs.h"
#include "fake_predictor.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/transitions.h"
#include "test_support.h"

using namespace ainb::studio;
using ainb::motion::Error;
using ainb::test::FakePredictor;

namespace {

class JobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ainb::test::ScratchDir("fixture");
    setenv("AINB_STATE_DIR", (dir_ + "/state").c_str(), 1);
    auto fake = std::make_unique<FakePredictor>();
    fake_ = fake.get();
    jobs_ = std::make_unique<PredictionJobs>(std::move(fake), "fake", /*low_priority=*/false);
    doc_.Set("samples", "3");
  }
  void TearDown() override {
    jobs_.reset();
    unsetenv("AINB_STATE_DIR");
  }
  // Waits for the worker (10 s at most) and applies its result.
  void Finish(PredictionJobs& jobs, StudioDocument& doc) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (jobs.Busy() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_FALSE(jobs.Busy()) << "the job did not finish in 10 s (" << JobStateName(jobs.State()) << ", " << jobs.Progress().stage << " " << jobs.Progress().step << ")";
    jobs.Poll(doc);
  }
  void Finish() { Finish(*jobs_, doc_); }

  std::string dir_;
  StudioDocument doc_;
  FakePredictor* fake_ = nullptr;
  std::unique_ptr<PredictionJobs> jobs_;
};

// Every joint's local rotation but the root's, frames [first, first + count).
std::vector<glm::quat> BodyRotations(const ainb::motion::Clip& c, int first, int count) {
  std::vector<glm::quat> r;
  for (int f = first; f < first + count; ++f)
    for (int j = 1; j < c.JointCount(); ++j) r.push_back(c.Rotation(f, j));
  return r;
}

bool SameBits(const std::vector<glm::quat>& a, const std::vector<glm::quat>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::quat)) == 0;
}

}  // namespace

TEST_F(JobsTest, WithoutModelsEveryStartSaysWhy) {
  PredictionJobs none(nullptr, "models not loaded: mdm.safetensors: no such file", false);
  EXPECT_FALSE(none.HasModels());
  EXPECT_EQ(none.TransitionFrames(), 0);
  try {
    none.StartPredict(doc_);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cannot predict: models not loaded: mdm.safetensors: no such file");
  }
  EXPECT_THROW(none.StartRetransition(doc_, ""), Error);
  EXPECT_THROW(none.StartPlaceTarget(doc_), Error);
}

TEST_F(JobsTest, PredictShowsEverySampleAfterTheSourcePrefix) {
  jobs_->StartPredict(doc_);
  Finish();
  ASSERT_TRUE(doc_.HasPrediction());
  EXPECT_EQ(fake_->predicts, 1);
  EXPECT_EQ(doc_.Session().action, "kick");  // the model's first action when none was set
  ASSERT_EQ(doc_.Display().size(), 3u);
  const auto [first, count] = doc_.HistoryRange();
  EXPECT_EQ(doc_.PrefixFrames(), first);
  const ainb::ml::PredictedSample& s = doc_.RawPrediction().samples[0];
  EXPECT_EQ(doc_.Displayed().FrameCount(), first + s.clip.FrameCount());
  EXPECT_EQ(doc_.GetPlayback().FrameCount(), doc_.Displayed().FrameCount());
  // The source before the history window is drawn as history.
  EXPECT_EQ(doc_.Display()[0].segments[0].first, 0);
  EXPECT_EQ(doc_.Display()[0].segments[0].count, first + count);
  EXPECT_EQ(doc_.Display()[0].segments[1].kind, ainb::renderer::SegmentKind::kTransition);
  EXPECT_TRUE(doc_.Dirty());
  EXPECT_TRUE(doc_.CanPlaceTarget());
  EXPECT_EQ(jobs_->Started(JobOutput::Kind::kPredict), 1);
}

// The sampling settings of the Predict panel reach the predictor: steps,
// the steps' noise (the tool's default until set) and guidance.
TEST_F(JobsTest, SamplingSettingsReachThePredictor) {
  EXPECT_DOUBLE_EQ(jobs_->OptionsFor(doc_.Session()).ddim_eta, ainb::ml::kDefaultDdimEta);
  doc_.Set("steps", "7");
  doc_.Set("eta", "0.25");
  doc_.Set("guidance", "2");
  const ainb::ml::PredictOptions o = jobs_->OptionsFor(doc_.Session());
  EXPECT_EQ(o.diffusion_steps, 7);
  EXPECT_DOUBLE_EQ(o.ddim_eta, 0.25);
  EXPECT_DOUBLE_EQ(o.guidance, 2.0);
}

TEST_F(JobsTest, SelectCompareAndFootLock) {
  jobs_->StartPredict(doc_);
  Finish();
  doc_.Select(7);  // clamped
  EXPECT_EQ(doc_.Chosen(), 2);
  EXPECT_EQ(&doc_.Displayed(), doc_.Display()[2].clip.get());
  doc_.SetCompare("inertialization");
  ASSERT_NE(doc_.Compare().prepared, nullptr);
  EXPECT_EQ(doc_.Compare().method, "inertialization");
  EXPECT_EQ(doc_.Compare().clip->FrameCount(), doc_.Displayed().FrameCount());
  doc_.Select(0);  // the ghost follows the chosen sample
  EXPECT_EQ(doc_.Compare().clip->FrameCount(), doc_.Display()[0].clip->FrameCount());
  EXPECT_THROW(doc_.SetCompare("cubic"), Error);
  EXPECT_EQ(doc_.Compare().method, "inertialization");
  doc_.SetCompare("none");
  EXPECT_EQ(doc_.Compare().prepared, nullptr);
  // Off: what is shown is the models' own motion; the raw stays the same either way.
  const auto raw = BodyRotations(doc_.RawPrediction().samples[0].clip, 0, doc_.RawPrediction().samples[0].clip.FrameCount());
  doc_.SetFootLock(false);
  EXPECT_TRUE(SameBits(BodyRotations(doc_.Prediction().samples[0].clip, 0, doc_.Prediction().samples[0].clip.FrameCount()), raw));
  doc_.SetFootLock(true);
  EXPECT_TRUE(SameBits(BodyRotations(doc_.RawPrediction().samples[0].clip, 0, doc_.RawPrediction().samples[0].clip.FrameCount()), raw));
}

// The compare ghost gets the samples' cleanup: made from the models' own
// frames and, with the foot lock on, locked after the history as they are,
// its raw figures beside; the Inspect panel's rows say which is which.
TEST_F(JobsTest, TheCompareGhostGoesThroughTheFootLockAsTheSamplesDo) {
  doc_.Set("turn", "90");
  jobs_->StartPredict(doc_);
  Finish();
  doc_.Select(1);
  doc_.SetCompare("inertialization");
  const ainb::ml::PredictedSample& s = doc_.RawPrediction().samples[1];
  const ainb::ml::PredictedSegment tr = s.segments[1];
  ASSERT_EQ(tr.kind, ainb::motion::SegmentKind::kTransition);
  const ainb::motion::Clip before = s.clip.Slice(0, tr.first);
  const ainb::motion::Clip after = s.clip.Slice(tr.first + tr.count, s.clip.FrameCount() - tr.first - tr.count);
  const ainb::motion::Clip made = ainb::motion::MakeTransition(ainb::motion::TransitionMethod::kInertialization, before, after, tr.count);
  const ainb::motion::SlidingStats raw = ainb::motion::AnalyzeContacts(made).stats;
  ASSERT_GT(raw.mean_sliding_cm_s, 5.0) << "the fake's inertialization transition should slide for this test to mean anything";
  const int p = doc_.PrefixFrames();

  // Lock on (the default): the ghost's transition is held, its history untouched.
  ASSERT_TRUE(doc_.Session().foot_lock);
  const ainb::motion::Clip& ghost = *doc_.Compare().clip;
  EXPECT_DOUBLE_EQ(doc_.Compare().raw_sliding.mean_sliding_cm_s, raw.mean_sliding_cm_s);
  EXPECT_LT(doc_.Compare().sliding.mean_sliding_cm_s, 0.5 * raw.mean_sliding_cm_s);
  EXPECT_TRUE(SameBits(BodyRotations(ghost, p, s.history_frames), BodyRotations(s.clip, 0, s.history_frames)));
  EXPECT_FALSE(SameBits(BodyRotations(ghost, p + tr.first, tr.count), BodyRotations(made, 0, tr.count)));
  std::vector<TransitionSlidingRow> rows = doc_.TransitionSlidingRows();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].label, "AinB-VAE (lock)");
  EXPECT_EQ(rows[1].label, "AinB-VAE raw");
  EXPECT_EQ(rows[2].label, "inertialization (lock)");
  EXPECT_EQ(rows[3].label, "inertialization raw");
  EXPECT_DOUBLE_EQ(rows[0].sliding.mean_sliding_cm_s, doc_.Prediction().samples[1].transition_sliding.mean_sliding_cm_s);
  EXPECT_DOUBLE_EQ(rows[1].sliding.mean_sliding_cm_s, s.transition_sliding.mean_sliding_cm_s);
  EXPECT_DOUBLE_EQ(rows[2].sliding.mean_sliding_cm_s, doc_.Compare().sliding.mean_sliding_cm_s);
  EXPECT_DOUBLE_EQ(rows[3].sliding.mean_sliding_cm_s, raw.mean_sliding_cm_s);

  // Off: the baseline's own frames, one row each.
  doc_.SetFootLock(false);
  EXPECT_TRUE(SameBits(BodyRotations(*doc_.Compare().clip, p + tr.first, tr.count), BodyRotations(made, 0, tr.count)));
  EXPECT_DOUBLE_EQ(doc_.Compare().sliding.mean_sliding_cm_s, raw.mean_sliding_cm_s);
  rows = doc_.TransitionSlidingRows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].label, "AinB-VAE");
  EXPECT_EQ(rows[1].label, "inertialization");
  doc_.SetCompare("none");
  EXPECT_EQ(doc_.TransitionSlidingRows().size(), 1u);
}

TEST_F(JobsTest, RetransitionKeepsTheTargetsAndChainAddsAStage) {
  jobs_->StartPredict(doc_);
  Finish();
  const ainb::ml::PredictedSample before = doc_.RawPrediction().samples[1];
  const ainb::ml::PredictedSegment tg = before.segments[2];
  jobs_->StartRetransition(doc_, "Run");
  Finish();
  EXPECT_EQ(fake_->predicts, 1);
  EXPECT_EQ(fake_->retransitions, 3);
  EXPECT_EQ(doc_.Session().transition_gait, "Run");
  EXPECT_GT(doc_.Session().transition_seed, 0u);
  const ainb::ml::PredictedSample& after = doc_.RawPrediction().samples[1];
  EXPECT_TRUE(SameBits(BodyRotations(after.clip, tg.first, tg.count), BodyRotations(before.clip, tg.first, tg.count)));
  EXPECT_NE(after.clip.RootTranslation(before.segments[1].first + 3), before.clip.RootTranslation(before.segments[1].first + 3));
  EXPECT_THROW(jobs_->StartRetransition(doc_, "Hop"), Error);

  doc_.Select(1);
  jobs_->StartChain(doc_, "bow", "Walk");
  Finish();
  ASSERT_EQ(doc_.Session().chain.size(), 1u);
  EXPECT_EQ(doc_.Session().chain[0].from_sample, 1);
  EXPECT_EQ(doc_.Chosen(), 0);
  EXPECT_EQ(doc_.RawPrediction().samples[0].segments.size(), 5u);
  EXPECT_TRUE(doc_.CanPlaceTarget());  // its samples continue one sample: the last stage moves live
  EXPECT_THROW(jobs_->StartChain(doc_, "dance", "Walk"), Error);
}

namespace {

// The frames of every sample, bit for bit.
void ExpectSameFrames(const ainb::ml::Prediction& a, const ainb::ml::Prediction& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const auto& x = a.samples[i].clip;
    const auto& y = b.samples[i].clip;
    ASSERT_EQ(x.FrameCount(), y.FrameCount()) << "sample " << i;
    EXPECT_TRUE(SameBits(BodyRotations(x, 0, x.FrameCount()), BodyRotations(y, 0, y.FrameCount()))) << "sample " << i;
    for (int f = 0; f < x.FrameCount(); ++f) ASSERT_EQ(x.RootTranslation(f), y.RootTranslation(f)) << "sample " << i << " frame " << f;
  }
}

// What a session reopened from `doc` makes.
ainb::ml::Prediction Reopened(StudioDocument& doc, const std::string& path) {
  doc.SaveSessionTo(path);
  StudioDocument reopened;
  PredictionJobs jobs(std::make_unique<FakePredictor>(), "fake", /*low_priority=*/false);
  jobs.Open(reopened, path);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (jobs.Busy() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  jobs.Poll(reopened);
  if (!reopened.HasPrediction()) ADD_FAILURE() << "the reopened session made no prediction";
  return reopened.HasPrediction() ? reopened.RawPrediction() : ainb::ml::Prediction{};
}

}  // namespace

// A chain's last stage moves live as a one-stage prediction's target does:
// only its transitions are made anew, the first stage stays bit for bit, and
// the session keeps each stage's placement and regenerated transitions, so
// reopening it makes the frames shown; so does a turn moved with the
// distance left automatic.
TEST_F(JobsTest, ChainsMoveTheirLastStageLiveAndReopenAsShown) {
  doc_.Set("turn", "60");
  jobs_->StartPredict(doc_);
  Finish();
  doc_.Set("turn", "40");  // automatic distance: the one a prediction at 40 degrees places at
  jobs_->StartPlaceTarget(doc_);
  Finish();
  EXPECT_TRUE(doc_.Session().placement.auto_distance);
  ExpectSameFrames(doc_.RawPrediction(), Reopened(doc_, dir_ + "/one.json"));

  doc_.Select(1);
  jobs_->StartChain(doc_, "bow", "Walk");
  Finish();
  ASSERT_EQ(doc_.Session().chain.size(), 1u);
  EXPECT_FLOAT_EQ(doc_.Session().chain[0].placement.turn_deg, 40.0f);  // placed as the controls said
  const ainb::ml::Prediction chained = doc_.RawPrediction();
  const int last_tr = chained.samples[0].segments[3].first;
  jobs_->StartRetransition(doc_, "Jog");  // the last stage's transitions
  Finish();
  EXPECT_EQ(doc_.Session().chain[0].transition_gait, "Jog");
  EXPECT_GT(doc_.Session().chain[0].transition_seed, 0u);
  EXPECT_EQ(doc_.Session().transition_gait, "");  // the first stage's stay as they were
  ASSERT_TRUE(doc_.CanPlaceTarget());

  // A drag from the last stage's start; then a turn slider move.
  const glm::vec3 origin = doc_.PlacementOrigin();
  EXPECT_EQ(origin, chained.samples[0].clip.RootTranslation(last_tr - 1));
  const float yaw = ainb::motion::RootHeadingRad(chained.samples[0].clip, last_tr - 1);
  glm::vec3 ground;
  for (int k = 1; k <= 3; ++k) {  // ahead, sweeping to the left
    const float a = yaw + 0.2f * k, d = 1.0f + 0.2f * k;
    ground = origin + glm::vec3(d * std::sin(a), 0.0f, d * std::cos(a));
    ASSERT_TRUE(doc_.PlaceTargetAt(ground));
    jobs_->StartPlaceTarget(doc_);
  }
  Finish();
  ASSERT_FALSE(jobs_->Failure().has_value()) << *jobs_->Failure();
  EXPECT_FLOAT_EQ(doc_.Session().placement.turn_deg, 40.0f);  // the first stage's placement is kept
  EXPECT_FALSE(doc_.Session().chain[0].placement.auto_distance);
  for (size_t i = 0; i < doc_.RawPrediction().samples.size(); ++i) {
    SCOPED_TRACE(i);
    const ainb::ml::PredictedSample& s = doc_.RawPrediction().samples[i];
    const ainb::ml::PredictedSample& o = chained.samples[i];
    ASSERT_EQ(s.segments.size(), 5u);
    // Every frame before the last transition as it was; the last target starts at the ground point.
    EXPECT_TRUE(SameBits(BodyRotations(s.clip, 0, last_tr), BodyRotations(o.clip, 0, last_tr)));
    EXPECT_EQ(s.clip.RootTranslation(last_tr - 1), o.clip.RootTranslation(last_tr - 1));
    EXPECT_NEAR(s.clip.RootTranslation(s.segments[4].first).x, ground.x, 1e-3f);
    EXPECT_NEAR(s.clip.RootTranslation(s.segments[4].first).z, ground.z, 1e-3f);
    // The Inspect panel's sliding is the last transition's, as shown (locked).
    const ainb::ml::PredictedSample& shown = doc_.Prediction().samples[i];
    EXPECT_EQ(shown.transition_sliding.mean_sliding_cm_s,
              ainb::motion::AnalyzeContacts(shown.clip.Slice(shown.segments[3].first, shown.segments[3].count)).stats.mean_sliding_cm_s);
  }
  ExpectSameFrames(doc_.RawPrediction(), Reopened(doc_, dir_ + "/drag.json"));

  doc_.Set("distance", "auto");
  doc_.Set("turn", "-30");
  EXPECT_FLOAT_EQ(doc_.Session().chain[0].placement.turn_deg, -30.0f);
  jobs_->StartPlaceTarget(doc_);
  Finish();
  EXPECT_FLOAT_EQ(doc_.Session().placement.turn_deg, 40.0f);
  EXPECT_NEAR(doc_.RawPrediction().samples[2].turn_deg, -30.0f, 1e-4f);
  ExpectSameFrames(doc_.RawPrediction(), Reopened(doc_, dir_ + "/slider.json"));
}

TEST_F(JobsTest, FailuresAreReportedOnceAndKept) {
  doc_.EditSession().action = "dance";
  jobs_->StartPredict(doc_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (jobs_->State() != JobState::kFailed && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const auto failed = jobs_->Poll(doc_);
  ASSERT_TRUE(failed.has_value());
  EXPECT_NE(failed->find("unknown action 'dance'"), std::string::npos) << *failed;
  EXPECT_FALSE(jobs_->Poll(doc_).has_value());  // reported once
  EXPECT_TRUE(jobs_->Failure().has_value());    // kept until seen
  jobs_->ClearFailure();
  EXPECT_FALSE(doc_.HasPrediction());
}

TEST_F(JobsTest, ResultsOfSupersededAndStaleJobsAreNeverShown) {
  fake_->delay_ms = 200;
  jobs_->StartPredict(doc_);
  doc_.Set("samples", "2");
  jobs_->StartPredict(doc_);  // supersedes the first
  Finish();
  EXPECT_EQ(doc_.Prediction().samples.size(), 2u);
  // A job started before the source changed is dropped even if it finishes.
  jobs_->StartRetransition(doc_, "");
  doc_.LoadSource("builtin");
  Finish();
  EXPECT_FALSE(doc_.HasPrediction());
  // Loading through the jobs cancels the running job outright.
  jobs_->StartPredict(doc_);
  jobs_->Load(doc_, "builtin");
  Finish();
  EXPECT_FALSE(doc_.HasPrediction());
}

TEST_F(JobsTest, SaveAndReopenMakeTheSameFrames) {
  doc_.Set("turn", "60");
  jobs_->StartPredict(doc_);
  Finish();
  jobs_->StartRetransition(doc_, "Jog");
  Finish();
  doc_.Select(2);
  const std::string path = dir_ + "/session.json";
  doc_.SaveSessionTo(path);
  EXPECT_FALSE(doc_.Dirty());

  StudioDocument reopened;
  PredictionJobs jobs(std::make_unique<FakePredictor>(), "fake", /*low_priority=*/false);
  jobs.Open(reopened, path);
  EXPECT_TRUE(jobs.Busy() || reopened.HasPrediction() || jobs.State() == JobState::kDone);
  Finish(jobs, reopened);
  ASSERT_TRUE(reopened.HasPrediction());
  EXPECT_EQ(reopened.Chosen(), 2);
  EXPECT_EQ(reopened.Session().transition_gait, "Jog");
  ASSERT_EQ(reopened.RawPrediction().samples.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const auto& a = doc_.RawPrediction().samples[i].clip;
    const auto& b = reopened.RawPrediction().samples[i].clip;
    ASSERT_EQ(a.FrameCount(), b.FrameCount());
    EXPECT_TRUE(SameBits(BodyRotations(a, 0, a.FrameCount()), BodyRotations(b, 0, b.FrameCount()))) << "sample " << i;
    EXPECT_EQ(a.RootTranslation(a.FrameCount() - 1), b.RootTranslation(b.FrameCount() - 1)) << "sample " << i;
  }
  EXPECT_FALSE(reopened.Dirty());

  // The autosave is a session like any other: restoring it re-runs the same.
  std::filesystem::create_directories(StateDir());  // as the studio does before autosaving
  SaveSession(AutosavePath(), doc_.SessionToSave());
  StudioDocument restored;
  jobs.Open(restored, AutosavePath());
  Finish(jobs, restored);
  ASSERT_TRUE(restored.HasPrediction());
  EXPECT_EQ(restored.RawPrediction().samples[1].clip.RootTranslation(50), doc_.RawPrediction().samples[1].clip.RootTranslation(50));
  // A session whose history is gone keeps the open document.
  StudioSession gone = doc_.SessionToSave();
  gone.history_path = dir_ + "/gone.bvh";
  SaveSession(dir_ + "/gone.json", gone);
  EXPECT_THROW(jobs.Open(restored, dir_ + "/gone.json"), Error);
  EXPECT_TRUE(restored.HasPrediction());
}

// A live drag: a sequence of target moves, each superseding the last job.
// Only transitions are regenerated, the targets' own motion stays bit for
// bit, and the last move is the one shown.
TEST_F(JobsTest, LiveDragRegeneratesOnlyTransitions) {
  jobs_->StartPredict(doc_);
  Finish();
  const ainb::ml::Prediction original = doc_.RawPrediction();
  fake_->delay_ms = 20;  // slow enough that moves arrive while a job runs
  const auto [first, count] = doc_.HistoryRange();
  const glm::vec3 now = doc_.Source().RootTranslation(first + count - 1);
  const float yaw = ainb::motion::RootHeadingRad(doc_.Source(), first + count - 1);
  std::vector<glm::vec3> path;
  for (int k = 1; k <= 8; ++k) {  // sweeping from ahead to the left, further away
    const float a = yaw + 0.15f * k, d = 1.0f + 0.1f * k;
    path.push_back(now + glm::vec3(d * std::sin(a), 0.0f, d * std::cos(a)));
  }
  for (const glm::vec3& g : path) {
    ASSERT_TRUE(doc_.PlaceTargetAt(g));
    jobs_->StartPlaceTarget(doc_);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    jobs_->Poll(doc_);  // the UI polls every frame: intermediate results may show
  }
  Finish();
  EXPECT_EQ(fake_->predicts, 1);  // the targets were never regenerated
  EXPECT_EQ(jobs_->Started(JobOutput::Kind::kPlaceTarget), 8);
  EXPECT_LT(fake_->retransitions, 8 * 3);  // superseded jobs stopped early
  const ainb::motion::TargetPlacement last = ainb::motion::PlacementThrough(now, yaw, path.back());
  EXPECT_NEAR(doc_.Session().placement.turn_deg, last.turn_deg, 1e-3f);
  EXPECT_NEAR(doc_.Session().placement.distance_m, last.distance_m, 1e-4f);
  EXPECT_GT(doc_.Session().transition_seed, 0u);  // recorded, so a reopened session makes the same frames
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const ainb::ml::PredictedSample& o = original.samples[i];
    const ainb::ml::PredictedSample& s = doc_.RawPrediction().samples[i];
    const ainb::ml::PredictedSegment tg = s.segments[2];
    ASSERT_EQ(tg.first, o.segments[2].first);
    EXPECT_TRUE(SameBits(BodyRotations(s.clip, tg.first, tg.count), BodyRotations(o.clip, tg.first, tg.count)));
    // The last move's placement: the target starts at the last ground point ...
    const glm::vec3 start = s.clip.RootTranslation(tg.first);
    EXPECT_NEAR(start.x, path.back().x, 1e-3f);
    EXPECT_NEAR(start.z, path.back().z, 1e-3f);
    EXPECT_NEAR(s.turn_deg, last.turn_deg, 1e-3f);
    // ... and moved rigidly: its own path keeps its shape.
    for (int f = 1; f < tg.count; f += 7)
      EXPECT_NEAR(glm::distance(s.clip.RootTranslation(tg.first + f), start),
                  glm::distance(o.clip.RootTranslation(tg.first + f), o.clip.RootTranslation(tg.first)), 1e-4f);
    // The history is untouched; the transition was made for the new target.
    EXPECT_TRUE(SameBits(BodyRotations(s.clip, 0, tg.first - 10), BodyRotations(o.clip, 0, tg.first - 10)));
    EXPECT_NE(s.clip.RootTranslation(tg.first - 1), o.clip.RootTranslation(tg.first - 1));
  }
  // The playhead stays where the user looks during a drag.
  EXPECT_EQ(doc_.GetPlayback().FrameCount(), doc_.Displayed().FrameCount());
}
