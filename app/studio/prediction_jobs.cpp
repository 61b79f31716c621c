#include "app/studio/prediction_jobs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "motion/error.h"

namespace ainb::studio {
namespace {

// A stage's placement as the predictor's options (NaN = drawn / automatic).
void PlaceAs(ml::PredictOptions& o, const StagePlacement& p) {
  o.turn_deg = p.random_turn ? NAN : p.turn_deg;
  o.distance_m = p.auto_distance ? NAN : p.distance_m;
}

}  // namespace

PredictionJobs::PredictionJobs(std::unique_ptr<ml::Predictor> predictor, std::string status, bool low_priority)
    : predictor_(std::move(predictor)), status_(std::move(status)), worker_(std::make_unique<JobWorker<JobOutput>>(low_priority)) {
  if (predictor_) actions_ = predictor_->Actions();
}

PredictionJobs::~PredictionJobs() {
  worker_->Cancel();
  worker_.reset();  // joins the thread before the predictor goes
}

std::unique_ptr<PredictionJobs> PredictionJobs::Load(const std::string& model_dir, const std::string& mdm, const std::string& vae,
                                                     const std::string& sampler) {
  const ml::PredictorFiles files = ml::ResolvePredictorFiles(model_dir, mdm, vae, sampler);
  try {
    auto p = ml::Predictor::Load(files.mdm, files.vae, files.sampler);
    const std::string status = std::filesystem::path(files.mdm).filename().string() + " + " +
                               std::filesystem::path(files.vae).filename().string() + (p->HasSampler() ? " + sampler" : "");
    return std::make_unique<PredictionJobs>(std::move(p), status);
  } catch (const std::exception& e) {
    return std::make_unique<PredictionJobs>(nullptr, std::string("models not loaded: ") + e.what());
  }
}

void PredictionJobs::RequireModels() const {
  if (!predictor_) throw motion::Error("cannot predict: " + status_);
}

ml::PredictOptions PredictionJobs::OptionsFor(const StudioSession& s) const {
  ml::PredictOptions o;
  o.samples = s.samples;
  o.diffusion_steps = s.diffusion_steps;
  o.ddim_eta = s.ddim_eta;
  // A fixed scale only applies to a model trained for guidance.
  o.guidance = s.auto_guidance || !(predictor_ && predictor_->SupportsGuidance()) ? NAN : s.guidance;
  o.seed = s.seed;
  PlaceAs(o, s.placement);
  o.use_sampler = s.use_sampler;
  return o;
}

void PredictionJobs::StartJob(JobOutput::Kind kind, const StudioDocument& doc, const StudioSession& request, MakePrediction make,
                              int prefix_frames, bool restores_session) {
  failure_.reset();  // a new job: the last one's failure has been shown
  ++started_[static_cast<int>(kind)];
  const uint64_t generation = doc.Generation();
  worker_->Start([kind, request, generation, prefix_frames, restores_session, base = OptionsFor(request),
                  make = std::move(make)](const JobContext& ctx) {
    ml::PredictOptions o = base;  // reporting to the worker, so a superseded job stops early
    o.progress = [&ctx](const std::string& stage, int k, int n) { return ctx.Report(stage, k, n); };
    JobOutput out;
    out.kind = kind;
    out.request = request;
    out.generation = generation;
    out.prefix_frames = prefix_frames;
    out.restores_session = restores_session;
    out.prediction = make(o);
    return out;
  });
}

void PredictionJobs::StartPredict(StudioDocument& doc, bool restores_session) {
  RequireModels();
  if (doc.Session().action.empty() && !actions_.empty()) doc.EditSession().action = actions_[0];
  const motion::Clip history = doc.HistoryClip();
  const StudioSession request = doc.Session();
  ml::Predictor* p = predictor_.get();
  StartJob(JobOutput::Kind::kPredict, doc, request, [p, history, request](const ml::PredictOptions& o) {
    ml::Prediction pred = p->Predict(history, request.action, GaitOrThrow(request.gait), o);
    // A session re-run: the regenerated transitions and chained stages too.
    if (!request.transition_gait.empty() || request.transition_seed > 0) {
      const motion::Gait g = GaitOrThrow(request.transition_gait.empty() ? request.gait : request.transition_gait);
      pred.samples = p->RetransitionAll(pred.samples, g, request.transition_seed, o);
    }
    for (const ChainedStage& st : request.chain) {
      ml::PredictOptions co = o;
      co.seed = st.seed;
      PlaceAs(co, st.placement);
      const int from = std::min<int>(st.from_sample, static_cast<int>(pred.samples.size()) - 1);
      ml::Prediction next = p->Continue(pred.samples[from], st.action, GaitOrThrow(st.gait), co);
      if (!st.transition_gait.empty() || st.transition_seed > 0) {
        const motion::Gait g = GaitOrThrow(st.transition_gait.empty() ? st.gait : st.transition_gait);
        next.samples = p->RetransitionAll(next.samples, g, st.transition_seed, co);
      }
      next.mdm_ms += pred.mdm_ms;
      next.vae_ms += pred.vae_ms;
      pred = std::move(next);
    }
    return pred;
  }, doc.HistoryRange().first, restores_session);
}

void PredictionJobs::StartRetransition(StudioDocument& doc, const std::string& gait) {
  RequireModels();
  if (!doc.HasPrediction()) throw motion::Error("no prediction to make new transitions for");
  if (!gait.empty()) GaitOrThrow(gait);  // validates before the job
  StudioSession request = doc.Session();
  // The last stage's transitions (a chain's last, else the first stage's).
  uint64_t& seed = request.LastTransitionSeed();
  seed = seed + 1000 + request.LastSeed();  // a new z
  request.LastTransitionGait() = gait;
  const ml::Prediction current = doc.RawPrediction();  // the models' own targets, re-locked after
  const motion::Gait g = GaitOrThrow(gait.empty() ? request.LastGait() : gait);
  ml::Predictor* p = predictor_.get();
  StartJob(JobOutput::Kind::kRetransition, doc, request, [p, current, g, seed](const ml::PredictOptions& o) {
    ml::Prediction pred = current;
    pred.samples = p->RetransitionAll(current.samples, g, seed, o);
    return pred;
  });
}

void PredictionJobs::StartChain(StudioDocument& doc, const std::string& action, const std::string& gait) {
  RequireModels();
  if (!doc.HasPrediction()) throw motion::Error("no prediction to continue");
  predictor_->RequireAction(action);
  GaitOrThrow(gait);
  StudioSession request = doc.Session();
  // Placed as the controls say now (the last stage's placement).
  const ChainedStage st{action, gait, request.seed + 7919ull * (request.chain.size() + 1), request.chosen_sample,
                        request.LastPlacement()};
  request.chain.push_back(st);
  // The models' own frames, as a reopened session continues them (the foot
  // lock then runs over the whole chain, as over any prediction).
  const ml::PredictedSample from = doc.RawPrediction().samples[request.chosen_sample];
  ml::Predictor* p = predictor_.get();
  StartJob(JobOutput::Kind::kChain, doc, request, [p, from, st](const ml::PredictOptions& o) {
    ml::PredictOptions co = o;
    co.seed = st.seed;
    PlaceAs(co, st.placement);
    return p->Continue(from, st.action, GaitOrThrow(st.gait), co);
  });
}

void PredictionJobs::StartPlaceTarget(StudioDocument& doc) {
  RequireModels();
  if (!doc.CanPlaceTarget()) throw motion::Error("moving the target needs a prediction whose samples share their last transition's start");
  StudioSession request = doc.Session();
  // The last stage's targets (a chain's last, else the first stage's).
  uint64_t& seed = request.LastTransitionSeed();
  if (seed == 0) seed = 1000 + request.LastSeed();  // then kept over the whole drag
  const ml::Prediction current = doc.RawPrediction();
  ml::PredictOptions at;
  PlaceAs(at, request.LastPlacement());
  const motion::Gait stage_gait = GaitOrThrow(request.LastGait());
  std::vector<ml::PredictedSample> placed;
  for (const ml::PredictedSample& s : current.samples)
    // A drawn turn stays each sample's own, an automatic distance is the
    // one a prediction at the new turn gives: the reopened session's.
    placed.push_back(ml::WithTargetPlaced(s, ml::PlacementFor(s, at.turn_deg, at.distance_m, stage_gait)));
  const std::string& tg = request.LastTransitionGait();
  const motion::Gait g = tg.empty() ? stage_gait : GaitOrThrow(tg);
  ml::Predictor* p = predictor_.get();
  StartJob(JobOutput::Kind::kPlaceTarget, doc, request,
           [p, current, placed = std::move(placed), g, seed](const ml::PredictOptions& o) {
             ml::Prediction pred = current;
             pred.samples = p->RetransitionAll(placed, g, seed, o);
             return pred;
           });
}

void PredictionJobs::Load(StudioDocument& doc, const std::string& path) {
  worker_->Cancel();
  doc.LoadSource(path);
}

void PredictionJobs::Open(StudioDocument& doc, const std::string& path) {
  worker_->Cancel();
  if (doc.OpenSession(path)) {
    StartPredict(doc, true);  // deterministic for the stored seeds; transitions and chain follow in the job
  }
}

std::optional<std::string> PredictionJobs::Poll(StudioDocument& doc) {
  std::optional<std::string> failed;
  if (worker_->State() == JobState::kFailed) {
    failed = worker_->Error();
    worker_->DismissError();
    failure_ = failed;  // cancellations end idle, never here (typed: motion::Cancelled)
  }
  if (auto r = worker_->TakeResult()) doc.ApplyResult(std::move(*r));
  return failed;
}

}  // namespace ainb::studio
