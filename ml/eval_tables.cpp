#include "ml/eval_tables.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "ml/model_files.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::ml::eval {
namespace {

// The same bootstrap resamples for every method of a setting.
uint64_t SettingSeed(const std::string& setting) {
  uint64_t h = 1469598103934665603ull;
  for (char c : setting) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

}  // namespace

json Summaries(const std::map<std::string, EvalCell>& methods, const std::string& setting, const FrechetReference* tr,
               const FrechetReference* te) {
  json out = json::object();
  for (const auto& [method, cell] : methods) out[method] = cell.Summary(tr, te, SettingSeed(setting));
  // Each locked row's FID_tr against its raw row's, paired (EvalCell::FidChange).
  for (const auto& [method, cell] : methods) {
    const auto locked = methods.find(LockRowName(method));
    if (!tr || locked == methods.end()) continue;
    const PairedFidChange c = EvalCell::FidChange(cell, locked->second, *tr, SettingSeed(setting));
    if (!std::isfinite(c.change) || !std::isfinite(c.ci.low)) continue;
    out[locked->first][kFidTrLockChangeKey] = c.change;
    out[locked->first]["ci95"][kFidTrLockChangeKey] = {c.ci.low, c.ci.high};
  }
  return out;
}

bool Wanted(const EvalOptions& o, const std::string& method) {
  return o.methods.empty() || std::find(o.methods.begin(), o.methods.end(), method) != o.methods.end();
}

std::vector<const motion::Clip*> Pointers(const std::vector<motion::Clip>& v) {
  std::vector<const motion::Clip*> p;
  for (const auto& c : v) p.push_back(&c);
  return p;
}

std::unique_ptr<RmiModel> LoadRmi(const EvalOptions& o, const std::string& model_dir, int t_b, const std::string& setting,
                                  json& meta) {
  if (!Wanted(o, "rmi")) return nullptr;
  const std::string file = RmiFile(t_b);
  std::error_code ec;
  if (!std::filesystem::exists(model_dir + "/" + file, ec)) {
    meta["missing"].push_back(setting + "/rmi (no " + file + ")");
    return nullptr;
  }
  auto rmi = RmiModel::Load(model_dir + "/" + file);
  if (rmi->TransitionFrames() != t_b)
    throw motion::Error(model_dir + "/" + file + ": makes " + std::to_string(rmi->TransitionFrames()) + " frames, not " +
                        std::to_string(t_b));
  meta["models"][setting + "/rmi"] = file;
  return rmi;
}

FrechetReference RealFeatures(Recognizer& rec, const std::vector<motion::Clip>& clips, const std::vector<std::string>& groups) {
  if (!groups.empty() && groups.size() != clips.size()) throw motion::Error("FID reference: one group per clip");
  std::vector<std::vector<float>> f;
  rec.Classify(Pointers(clips), &f);
  std::map<std::string, int> count;
  for (const std::string& g : groups) ++count[g];
  std::vector<double> w;
  for (const std::string& g : groups) w.push_back(1.0 / count[g]);
  return FrechetReference(FeatureGaussian::Fit(f, w));
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}


double UnreachableShare(const motion::FootLockResult& r, int edited_frames) {
  return static_cast<double>(r.unreachable_frames) / static_cast<double>(edited_frames);
}

motion::FootLockParams LockParams(const EvalOptions& o) {
  motion::FootLockParams p;
  if (std::isfinite(o.foot_lock_speed)) p.contact_speed_m_s = static_cast<float>(o.foot_lock_speed);
  if (std::isfinite(o.foot_lock_release)) p.release_reach_fraction = static_cast<float>(o.foot_lock_release);
  if (o.foot_lock_lookahead >= 0) p.release_lookahead_frames = o.foot_lock_lookahead;
  if (o.foot_lock_landing >= 0) p.landing_frames = o.foot_lock_landing;
  if (std::isfinite(o.foot_lock_clearance)) p.swing_clearance_m = static_cast<float>(o.foot_lock_clearance);
  if (std::isfinite(o.foot_lock_step_height)) p.step_height_m = static_cast<float>(o.foot_lock_step_height);
  if (std::isfinite(o.foot_lock_end_slide)) p.end_slide_limit_m = static_cast<float>(o.foot_lock_end_slide);
  if (o.foot_lock_fade) p.fade_release = true;
  if (o.foot_lock_no_heel_holds) p.heel_holds = false;
  if (o.foot_lock_heel_pivot) p.heel_pivot = true;
  if (o.foot_lock_hold) {
    p.steps = false;
    p.swing_clearance_m = 0.0f;
  }
  return p;
}

std::string SeedStage(const std::string& stage, size_t si, size_t seeds) {
  return seeds > 1 ? stage + " (seed " + std::to_string(si + 1) + "/" + std::to_string(seeds) + ")" : stage;
}

float HeadingChangeDeg(const motion::Clip& c, int from, int to) {
  return motion::WrapAngle(motion::RootHeadingRad(c, to) - motion::RootHeadingRad(c, from)) * 57.29578f;
}

}  // namespace ainb::ml::eval
