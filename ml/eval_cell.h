// What one method measured in one evaluation setting, unit by unit (a unit
// is one condition under one seed), and its summary: every figure with a 95%
// percentile-bootstrap interval over conditions and seeds (ml/stats.h).
// Torch-free header.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ml/stats.h"
#include "motion/clip.h"

namespace ainb::ml {

class FrechetReference;

// Figures that are a mean over units of a per-unit value.
enum UnitMetric : int {
  kAde = 0,      // m, best of N
  kApd,          // m
  kSliding,      // cm/s, transition + its two seam pairs, mean over samples
  kSkating,      // GMD ratio, same frame pairs
  kSeamPos,      // cm, seam_pos_jump_cm
  kSeamVel,      // cm/s, seam_vel_jump_cm_s
  kL2p,          // LaFAN1 L2P, mean over samples
  kL2q,          // LaFAN1 L2Q, mean over samples
  kContact,      // fraction of foot-joint frame pairs in contact, same pairs as kSliding
  kUnreachable,  // foot-lock rows: fraction of the frames the lock edited where a leg could not reach its target
  kRootJitter,   // cm, the root's frame-to-frame jitter (motion::RootJitterM), mean over samples: target rows over the whole target, transition rows over the generated frames (JoinedFeet)
  kUnitMetricCount
};
// metrics.json keys: "ade", "apd", "sliding_cm_s", "skating_ratio",
// "seam_pos_jump_cm", "seam_vel_jump_cm_s", "l2p", "l2q", "contact_ratio",
// "unreachable_ratio", "root_jitter_cm".
const char* UnitMetricKey(int metric);

// Feet and seams of a clip made of context + generated frames + context: the
// generated frames are [k1, k2), joined to context at k1 and k2 (both >= 2,
// k2 + 1 < frames). Sliding and skating over the pairs (k1-1, k1) ..
// (k2-1, k2), seam pairs in contact by height alone; seam jumps the mean of
// the two joins (motion::MeasureSeam); root jitter (cm) that of the frames
// [k1, k2), each against its two neighbours either side (context included),
// so a root that jumps within the transition shows.
struct JoinedFeet {
  double sliding_cm_s = 0, skating_ratio = 0, seam_pos_cm = 0, seam_vel_cm_s = 0, contact_ratio = 0, root_jitter_cm = 0;
};
JoinedFeet MeasureJoinedFeet(const motion::Clip& whole, int k1, int k2);

// How much a method's FID changes from one row to another measured on the
// same conditions (a method and its foot-locked row): the difference
// FID(b) - FID(a) with a paired 95% bootstrap interval, every resample
// drawing the same conditions and seeds for both rows, so what they share
// (which conditions were drawn, the small-sample inflation of a resample's
// FID) cancels out of it. The rows' own intervals, each resampled alone,
// are several times wider. NaN where either row lacks 8 feature rows or
// they share no condition.
struct PairedFidChange {
  double base = NAN;            // FID(a) over the shared conditions
  double change = NAN;          // FID(b) - FID(a)
  Interval ci{NAN, NAN};        // of the change (bias-shifted percentiles, ml/stats.h)
  int conditions = 0;           // shared
};

class EvalCell {
 public:
  struct Unit {
    int condition = 0;
    std::array<double, kUnitMetricCount> value;  // NaN: not measured
    int correct = 0, classified = 0;              // AF
    double npss_emd = 0.0, npss_power = 0.0;      // NPSS terms, mean over samples
    bool has_npss = false;
    int first_row = 0, rows = 0;                  // recogniser features
  };

  // A new unit for `condition` (all values NaN); returns its index.
  int AddUnit(int condition);
  Unit& At(int unit) { return units_[static_cast<size_t>(unit)]; }
  // Recogniser features and predictions of a unit's samples against `label`.
  void AddFeatures(int unit, const std::vector<std::vector<float>>& features, const std::vector<int>& predicted, int label);
  // Adds JoinedFeet averaged over samples.
  void SetFeet(int unit, const std::vector<JoinedFeet>& per_sample);
  int Conditions() const;

  // {"conditions": n, metric: value, ..., "ci95": {metric: [low, high]}}.
  // FIDs need >= 8 feature rows and a reference; `seed` fixes the resamples
  // (the same seed for every method of a setting resamples the same
  // conditions where their condition sets agree).
  nlohmann::json Summary(const FrechetReference* fid_train, const FrechetReference* fid_test, uint64_t seed) const;
  // PairedFidChange from a to b against `ref` (FidChange(raw, locked, ...)).
  static PairedFidChange FidChange(const EvalCell& a, const EvalCell& b, const FrechetReference& ref, uint64_t seed);

 private:
  std::vector<Unit> units_;
  std::vector<std::vector<float>> features_;
};

}  // namespace ainb::ml
