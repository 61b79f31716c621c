// A fake ml::Predictor for the studio's document, jobs and script tests:
// deterministic, fast, no models. Targets are pieces of the built-in walk
// (a different piece per sample) placed as the real predictor places them
// (motion/placement.h); transitions are interpolations. It counts its calls
// and can be slowed down to test cancellation and superseding.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "ml/predictor.h"
#include "motion/builtin_clip.h"
#include "motion/kinematics.h"
#include "motion/placement.h"
#include "motion/rotation.h"
#include "motion/transitions.h"

namespace ainb::test {

class FakePredictor : public ml::Predictor {
 public:
  static constexpr int kTransitionFrames = 10;
  static constexpr int kTargetFrames = 30;

  std::atomic<int> predicts{0}, retransitions{0};
  std::atomic<int> delay_ms{0};  // per Predict / Retransition call

  const std::vector<std::string>& Actions() const override { return actions_; }
  int TransitionFrames() const override { return kTransitionFrames; }
  int ContextFrames() const override { return 5; }
  int TargetFrames() const override { return kTargetFrames; }
  bool HasSampler() const override { return false; }
  bool SupportsGuidance() const override { return true; }
  double DefaultGuidance() const override { return 1.5; }
  float DefaultTurnRangeDeg() const override { return 74.0f; }

  ml::Prediction Predict(const motion::Clip& history, const std::string& action, motion::Gait gait,
                         const ml::PredictOptions& o) override {
    ++predicts;
    RequireAction(action);
    if (history.FrameCount() < ContextFrames()) throw motion::Error("fake: short history");
    Wait(o);
    ml::Prediction p;
    p.future_action = action;
    p.transition_gait = gait;
    const int last = history.FrameCount() - 1;
    for (int s = 0; s < o.samples; ++s) {
      // Each sample draws its own turn from the seed when asked to.
      const float turn = std::isnan(o.turn_deg) ? std::fmod(static_cast<float>(o.seed * 37 + s * 53), 148.0f) - 74.0f : o.turn_deg;
      const motion::Clip piece = walk_.Slice(static_cast<int>((o.seed * 7 + s * 5) % 20), kTargetFrames);
      const float dist = std::isnan(o.distance_m)
                             ? motion::DefaultPlacementDistanceM(gait, kTransitionFrames, turn, motion::TransitionEndSpeeds(history, last, piece))
                             : o.distance_m;
      const motion::Clip target = motion::PlaceTarget(piece, motion::PlacementStartAfter(history, last, {turn, dist}));
      p.samples.push_back(Assemble(history, target, turn, dist));
      p.samples.back().target_as_made = piece;
    }
    return p;
  }

  ml::Prediction PredictTo(const motion::Clip& history, const std::vector<motion::Clip>& targets, motion::Gait gait,
                           const ml::PredictOptions& o) override {
    ml::Prediction p;
    p.transition_gait = gait;
    const int last = history.FrameCount() - 1;
    for (const motion::Clip& piece : targets) {
      const float turn = std::isnan(o.turn_deg) ? 0.0f : o.turn_deg;
      const float dist = std::isnan(o.distance_m) ? 1.0f : o.distance_m;
      p.samples.push_back(Assemble(history, motion::PlaceTarget(piece, motion::PlacementStartAfter(history, last, {turn, dist})), turn, dist));
      p.samples.back().target_as_made = piece;
    }
    return p;
  }

  ml::PredictedSample Retransition(const ml::PredictedSample& sample, motion::Gait, uint64_t seed,
                                   const ml::PredictOptions& o) override {
    ++retransitions;
    Wait(o);
    const int tr = ml::LastTransitionSegment(sample);
    if (tr < 0) throw motion::Error("retransition: the sample has no transition followed by a target");
    const ml::PredictedSegment& ts = sample.segments[tr];
    const ml::PredictedSegment& gs = sample.segments[tr + 1];
    const motion::Clip history = sample.clip.Slice(0, ts.first);
    const motion::Clip target = sample.clip.Slice(gs.first, gs.count);
    ml::PredictedSample out = Assemble(history, target, sample.turn_deg, sample.distance_m, seed);
    out.segments = sample.segments;
    out.history_frames = sample.history_frames;
    out.target_as_made = sample.target_as_made;
    return out;
  }

 private:
  void Wait(const ml::PredictOptions& o) const {
    for (int waited = 0; waited < delay_ms; waited += 5) {
      if (o.progress && !o.progress("target", waited, delay_ms)) throw ml::PredictionCancelled();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (o.progress && !o.progress("transition", 1, 1)) throw ml::PredictionCancelled();
  }

  // history + transition + target; the seed lifts the transition's root by
  // seed x 0.1 mm, so a regenerated transition is told apart.
  static ml::PredictedSample Assemble(const motion::Clip& history, const motion::Clip& target, float turn, float dist,
                                      uint64_t seed = 0) {
    motion::Clip tr = motion::MakeTransition(motion::TransitionMethod::kInterpolation, history, target, kTransitionFrames);
    tr = motion::TransformClip(tr, 0.0f, glm::vec3(0.0f, 1e-4f * static_cast<float>(seed % 100), 0.0f));
    const int h = history.FrameCount();
    ml::PredictedSample ps{motion::ConcatClips({&history, &tr, &target}, "prediction")};
    using motion::SegmentKind;
    ps.segments = {{SegmentKind::kHistory, 0, h}, {SegmentKind::kTransition, h, kTransitionFrames},
                   {SegmentKind::kTarget, h + kTransitionFrames, target.FrameCount()}};
    ps.history_frames = h;
    ps.transition_frames = kTransitionFrames;
    ps.target_frames = target.FrameCount();
    ps.turn_deg = turn;
    ps.distance_m = dist;
    ps.transition_sliding = motion::AnalyzeContacts(tr).stats;
    return ps;
  }

  std::vector<std::string> actions_{"kick", "bow"};
  motion::Clip walk_ = motion::MakeBuiltinWalk();
};

}  // namespace ainb::test
