#include "ml/eval_cell.h"

#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include <torch/torch.h>

#include "ml/metrics.h"
#include "ml/stats.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/kinematics.h"

namespace ainb::ml {

const char* UnitMetricKey(int m) {
  static const char* keys[kUnitMetricCount] = {"ade", "apd", "sliding_cm_s", "skating_ratio", "seam_pos_jump_cm",
                                               "seam_vel_jump_cm_s", "l2p", "l2q", "contact_ratio",
                                               "unreachable_ratio", "root_jitter_cm"};
  return m >= 0 && m < kUnitMetricCount ? keys[m] : "?";
}

namespace {

// Per-unit moments of the recogniser features, units x (1 + d + d*d): row
// count, sum, sum of outer products. A set of units' Gaussian is a sum of
// rows, so a bootstrap resample's is one weighted sum (a matrix product).
torch::Tensor UnitMoments(const std::vector<EvalCell::Unit>& units, const std::vector<std::vector<float>>& features) {
  const int64_t d = static_cast<int64_t>(features[0].size()), U = static_cast<int64_t>(units.size());
  auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  std::vector<double> flat;
  flat.reserve(features.size() * static_cast<size_t>(d));
  for (const std::vector<float>& r : features) flat.insert(flat.end(), r.begin(), r.end());
  const torch::Tensor rows = torch::from_blob(flat.data(), {static_cast<int64_t>(features.size()), d}, f64);
  torch::Tensor mom = torch::zeros({U, 1 + d + d * d}, f64);
  for (int64_t u = 0; u < U; ++u) {
    const EvalCell::Unit& un = units[static_cast<size_t>(u)];
    if (un.rows == 0) continue;
    const torch::Tensor x = rows.narrow(0, un.first_row, un.rows);
    mom[u][0] = static_cast<double>(un.rows);
    mom[u].narrow(0, 1, d).copy_(x.sum(0));
    mom[u].narrow(0, 1 + d, d * d).copy_(x.t().matmul(x).reshape({d * d}));
  }
  return mom;
}

// The Gaussian of summed moments (1 + d + d*d) and its row count.
std::pair<FeatureGaussian, double> GaussianOf(const torch::Tensor& m, int64_t d) {
  FeatureGaussian g;
  const double n = m[0].item<double>();
  g.dim = static_cast<int>(d);
  const torch::Tensor mean = m.narrow(0, 1, d) / n;
  const torch::Tensor cov = (m.narrow(0, 1 + d, d * d).reshape({d, d}) - n * torch::outer(mean, mean)) / (n - 1.0);
  const torch::Tensor mc = mean.contiguous(), cc = cov.contiguous();
  g.mean.assign(mc.data_ptr<double>(), mc.data_ptr<double>() + d);
  g.cov.assign(cc.data_ptr<double>(), cc.data_ptr<double>() + d * d);
  return {g, n};
}

// (resamples x units) counts of how often each resample drew each unit.
torch::Tensor DrawCounts(const std::vector<std::vector<int>>& draws, int64_t units) {
  std::vector<double> count(draws.size() * static_cast<size_t>(units), 0.0);
  for (size_t b = 0; b < draws.size(); ++b)
    for (int u : draws[b]) count[b * static_cast<size_t>(units) + static_cast<size_t>(u)] += 1.0;
  return torch::from_blob(count.data(), {static_cast<int64_t>(draws.size()), units}, torch::TensorOptions().dtype(torch::kFloat64))
      .clone();
}

}  // namespace

JoinedFeet MeasureJoinedFeet(const motion::Clip& whole, int k1, int k2) {
  const std::vector<glm::vec3> pos = motion::GlobalPositions(whole);
  const motion::Span<const glm::vec3> span(pos);
  const int n = whole.FrameCount();
  const motion::ContactAnalysis a = motion::AnalyzeContacts(span, n, whole.Fps());
  const motion::SlidingStats s = motion::SlidingOverPairs(a, span, n, whole.Fps(), k1, k2, true);
  const motion::SeamJump j1 = motion::MeasureSeam(span, n, whole.Fps(), k1), j2 = motion::MeasureSeam(span, n, whole.Fps(), k2);
  const double jitter_cm = 100.0 * motion::RootJitterM(whole.Slice(k1 - 2, k2 - k1 + 4));
  return {s.mean_sliding_cm_s, s.skating_ratio, 0.5 * (j1.pos_cm + j2.pos_cm), 0.5 * (j1.vel_cm_s + j2.vel_cm_s), s.contact_ratio,
          jitter_cm};
}

int EvalCell::AddUnit(int condition) {
  Unit u;
  u.condition = condition;
  u.value.fill(NAN);
  u.first_row = static_cast<int>(features_.size());
  units_.push_back(u);
  return static_cast<int>(units_.size()) - 1;
}

void EvalCell::AddFeatures(int unit, const std::vector<std::vector<float>>& f, const std::vector<int>& predicted, int label) {
  Unit& u = At(unit);
  if (u.first_row + u.rows != static_cast<int>(features_.size()))
    throw motion::Error("eval: a unit's features must be added before the next unit's");
  for (size_t i = 0; i < f.size(); ++i) {
    features_.push_back(f[i]);
    u.correct += predicted[i] == label;
    ++u.classified;
    ++u.rows;
  }
}

void EvalCell::SetFeet(int unit, const std::vector<JoinedFeet>& per_sample) {
  if (per_sample.empty()) return;
  double s[6] = {0, 0, 0, 0, 0, 0};
  for (const JoinedFeet& j : per_sample) {
    s[0] += j.sliding_cm_s, s[1] += j.skating_ratio, s[2] += j.seam_pos_cm, s[3] += j.seam_vel_cm_s, s[4] += j.contact_ratio;
    s[5] += j.root_jitter_cm;
  }
  const double n = static_cast<double>(per_sample.size());
  Unit& u = At(unit);
  u.value[kSliding] = s[0] / n, u.value[kSkating] = s[1] / n, u.value[kSeamPos] = s[2] / n, u.value[kSeamVel] = s[3] / n;
  u.value[kContact] = s[4] / n, u.value[kRootJitter] = s[5] / n;
}

PairedFidChange EvalCell::FidChange(const EvalCell& a, const EvalCell& b, const FrechetReference& ref, uint64_t seed) {
  PairedFidChange out;
  if (a.features_.size() < 8 || b.features_.size() < 8 || a.features_[0].size() != b.features_[0].size()) return out;
  // Units paired by condition and by their order within it (its seeds).
  std::map<int, std::vector<int>> ua, ub;
  for (size_t i = 0; i < a.units_.size(); ++i) ua[a.units_[i].condition].push_back(static_cast<int>(i));
  for (size_t i = 0; i < b.units_.size(); ++i) ub[b.units_[i].condition].push_back(static_cast<int>(i));
  std::vector<int64_t> ia, ib;
  std::vector<std::vector<int>> groups;
  for (const auto& [c, la] : ua) {
    const auto it = ub.find(c);
    if (it == ub.end()) continue;
    std::vector<int> g;
    for (size_t k = 0; k < std::min(la.size(), it->second.size()); ++k) {
      g.push_back(static_cast<int>(ia.size()));
      ia.push_back(la[k]);
      ib.push_back(it->second[k]);
    }
    if (!g.empty()) groups.push_back(std::move(g));
  }
  if (groups.empty()) return out;
  const int64_t d = static_cast<int64_t>(a.features_[0].size());
  const torch::Tensor pa = UnitMoments(a.units_, a.features_).index_select(0, torch::tensor(ia, torch::kLong));
  const torch::Tensor pb = UnitMoments(b.units_, b.features_).index_select(0, torch::tensor(ib, torch::kLong));
  auto fid = [&](const torch::Tensor& m) {
    const auto [g, n] = GaussianOf(m, d);
    return n >= 8 ? ref.DistanceTo(g) : NAN;
  };
  out.conditions = static_cast<int>(groups.size());
  out.base = fid(pa.sum(0));
  out.change = fid(pb.sum(0)) - out.base;
  const torch::Tensor counts = DrawCounts(BootstrapDraws(groups, kFidBootstrapResamples, seed), static_cast<int64_t>(ia.size()));
  const torch::Tensor ra = counts.matmul(pa), rb = counts.matmul(pb);
  std::vector<double> v;
  for (int64_t r = 0; r < counts.size(0); ++r) v.push_back(fid(rb[r]) - fid(ra[r]));
  out.ci = BiasShiftedInterval(std::move(v), out.change, 0.95, -std::numeric_limits<double>::infinity());
  return out;
}

int EvalCell::Conditions() const {
  std::map<int, int> c;
  for (const Unit& u : units_) c[u.condition] = 1;
  return static_cast<int>(c.size());
}

nlohmann::json EvalCell::Summary(const FrechetReference* fid_train, const FrechetReference* fid_test, uint64_t seed) const {
  nlohmann::json j = {{"conditions", Conditions()}};
  nlohmann::json ci = nlohmann::json::object();
  if (units_.empty()) return j;
  // Units grouped by condition (one per seed).
  std::map<int, std::vector<int>> by_condition;
  for (size_t i = 0; i < units_.size(); ++i) by_condition[units_[i].condition].push_back(static_cast<int>(i));
  std::vector<std::vector<int>> groups;
  for (auto& [c, g] : by_condition) groups.push_back(g);
  std::vector<int> all(units_.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  auto put = [&](const std::string& key, const std::function<double(const std::vector<int>&)>& stat, int resamples) {
    const double v = stat(all);
    if (!std::isfinite(v)) return;
    j[key] = v;
    const Interval in = BootstrapInterval(groups, resamples, seed, stat);
    ci[key] = {in.low, in.high};
  };
  for (int m = 0; m < kUnitMetricCount; ++m) {
    put(UnitMetricKey(m), [&](const std::vector<int>& us) {
      double s = 0.0;
      int n = 0;
      for (int u : us)
        if (std::isfinite(units_[u].value[m])) s += units_[u].value[m], ++n;
      return n ? s / n : NAN;
    }, kBootstrapResamples);
  }
  put("af", [&](const std::vector<int>& us) {
    int c = 0, n = 0;
    for (int u : us) c += units_[u].correct, n += units_[u].classified;
    return n ? static_cast<double>(c) / n : NAN;
  }, kBootstrapResamples);
  put("npss", [&](const std::vector<int>& us) {
    double e = 0.0, p = 0.0;
    bool any = false;
    for (int u : us)
      if (units_[u].has_npss) e += units_[u].npss_emd, p += units_[u].npss_power, any = true;
    return any && p > 0.0 ? e / p : NAN;
  }, kBootstrapResamples);
  // FIDs from per-unit moments: a resample's moments are a weighted sum of
  // them (weights = how often it drew each unit), one matrix product for all.
  if (features_.size() >= 8 && (fid_train || fid_test)) {
    const int64_t d = static_cast<int64_t>(features_[0].size());
    const torch::Tensor mom = UnitMoments(units_, features_);
    const torch::Tensor resampled = DrawCounts(BootstrapDraws(groups, kFidBootstrapResamples, seed), mom.size(0)).matmul(mom);
    const torch::Tensor whole = mom.sum(0);
    for (const auto& [key, ref] : {std::make_pair("fid_tr", fid_train), std::make_pair("fid_te", fid_test)}) {
      if (!ref) continue;
      const double point = ref->DistanceTo(GaussianOf(whole, d).first);
      j[key] = point;
      std::vector<double> v;
      for (int64_t b = 0; b < resampled.size(0); ++b) {
        const auto [g, n] = GaussianOf(resampled[b], d);
        v.push_back(n >= 8 ? ref->DistanceTo(g) : NAN);
      }
      const Interval in = BiasShiftedInterval(std::move(v), point);
      ci[key] = {in.low, in.high};
    }
  }
  j["ci95"] = ci;
  return j;
}

}  // namespace ainb::ml
