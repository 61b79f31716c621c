// The studio's prediction jobs: the models (any ml::Predictor: the shipped
// two-stage one, or a fake in tests), the background worker, and the start
// and poll of predict / retransition / chain / place-target jobs over a
// StudioDocument. No UI, no GL (tests/app/test_prediction_jobs.cpp).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/studio/document.h"
#include "app/studio/worker.h"
#include "ml/predictor.h"

namespace ainb::studio {

class PredictionJobs {
 public:
  // predictor may be null: then `status` says why ("models not loaded: ...")
  // and every Start throws motion::Error with it.
  // low_priority: the worker thread runs below the UI (worker.h).
  PredictionJobs(std::unique_ptr<ml::Predictor> predictor, std::string status, bool low_priority = true);
  // The predictor from a model folder and explicit files (ml::ResolvePredictorFiles);
  // a load failure leaves it null with the reason in Status().
  static std::unique_ptr<PredictionJobs> Load(const std::string& model_dir, const std::string& mdm, const std::string& vae,
                                              const std::string& sampler);
  ~PredictionJobs();

  bool HasModels() const { return predictor_ != nullptr; }
  const std::string& Status() const { return status_; }
  const std::vector<std::string>& Actions() const { return actions_; }
  const ml::Predictor* Model() const { return predictor_.get(); }
  // The transition model's length (frames), for the placement preview; 0
  // without models.
  int TransitionFrames() const { return predictor_ ? predictor_->TransitionFrames() : 0; }

  // The prediction options a session asks for.
  ml::PredictOptions OptionsFor(const StudioSession& s) const;

  // Each Start supersedes a running job (its result is never applied).
  // Throws motion::Error when there are no models, no prediction to work on
  // (retransition, chain, place target) or a bad setting (short history).
  void StartPredict(StudioDocument& doc) { StartPredict(doc, false); }
  // New transitions for every sample's last stage, targets kept; gait "" =
  // the stage's own. Recorded in that stage (StudioSession::LastTransitionSeed).
  void StartRetransition(StudioDocument& doc, const std::string& gait);
  // One more stage after the chosen sample (the models' own frames), placed
  // as the controls say now (StudioSession::LastPlacement).
  void StartChain(StudioDocument& doc, const std::string& action, const std::string& gait);
  // The live move: every sample's last target placed at the last stage's
  // turn and distance (its own motion kept, ml::PlacementFor and
  // ml::WithTargetPlaced), then only those transitions regenerated, with the
  // stage's transition seed (set now if it was 0) so that reopening the
  // session makes the same frames.
  void StartPlaceTarget(StudioDocument& doc);

  // Loads a source / opens a session, cancelling any running job first; a
  // session with a prediction re-runs it.
  void Load(StudioDocument& doc, const std::string& path);
  void Open(StudioDocument& doc, const std::string& path);

  // Applies a finished job to the document (one from before the document's
  // last change is dropped). Returns the message of a job that failed since
  // the last Poll (also kept in Failure() until ClearFailure()).
  std::optional<std::string> Poll(StudioDocument& doc);
  const std::optional<std::string>& Failure() const { return failure_; }
  void ClearFailure() { failure_.reset(); }

  void Cancel() { worker_->Cancel(); }
  bool Busy() const { return worker_->Busy(); }
  JobState State() const { return worker_->State(); }
  JobProgress Progress() const { return worker_->Progress(); }
  double LastJobMs() const { return worker_->LastJobMs(); }
  // Jobs started so far, per kind (tests, the studio's statistics).
  int Started(JobOutput::Kind kind) const { return started_[static_cast<int>(kind)]; }

 private:
  void RequireModels() const;
  // restores_session: the re-run of an opened session (leaves it clean).
  void StartPredict(StudioDocument& doc, bool restores_session);
  // Makes the job's prediction on the worker from the session's options
  // (reporting progress, so it can be cancelled).
  using MakePrediction = std::function<ml::Prediction(const ml::PredictOptions&)>;
  void StartJob(JobOutput::Kind kind, const StudioDocument& doc, const StudioSession& request, MakePrediction make,
                int prefix_frames = 0, bool restores_session = false);

  std::unique_ptr<ml::Predictor> predictor_;  // before worker_: outlives the worker thread
  std::string status_;
  std::vector<std::string> actions_;
  std::unique_ptr<JobWorker<JobOutput>> worker_;
  std::optional<std::string> failure_;
  int started_[4] = {0, 0, 0, 0};
};

}  // namespace ainb::studio
