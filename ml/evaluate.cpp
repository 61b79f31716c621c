#include "ml/evaluate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "ml/contact_eval.h"
#include "ml/eval_cell.h"
#include "ml/eval_tables.h"
#include "ml/metrics.h"
#include "ml/model_files.h"
#include "ml/stats.h"
#include "ml/predictor.h"
#include "ml/recognizer.h"
#include "ml/rmi.h"
#include "ml/transition_model.h"
#include "ml/wat.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/transitions.h"

namespace ainb::ml {
namespace eval {
namespace {

// Global quaternions (LaFAN1 features) of the transition frames of a
// canonical window: rows [kContext, kContext + t_b).
std::vector<float> TransitionQuats(const motion::Clip& window, int t_b) {
  const std::vector<float> q = GlobalQuaternionFeatures(window);
  const size_t per = q.size() / static_cast<size_t>(window.FrameCount());
  return {q.begin() + static_cast<std::ptrdiff_t>(kContext * per), q.begin() + static_cast<std::ptrdiff_t>((kContext + t_b) * per)};
}

}  // namespace

// ---- Table 1: in-betweening on gait windows ----
void InbetweeningTable(const EvalOptions& o, const motion::Dataset& data, const std::string& model_dir, int t_b,
                       Recognizer& gait_rec, json& result, json& meta) {
  const std::string T = "T" + std::to_string(t_b);
  // The learned methods available for this length.
  std::vector<std::pair<std::string, std::unique_ptr<TransitionModel>>> models;
  auto try_load = [&](const std::string& key, const std::string& file, const std::string& sampler) {
    if (!Wanted(o, key)) return;
    std::error_code ec;
    if (!std::filesystem::exists(model_dir + "/" + file, ec) || (!sampler.empty() && !std::filesystem::exists(model_dir + "/" + sampler, ec))) {
      meta["missing"].push_back(T + "/" + key + " (no " + file + (sampler.empty() ? "" : " + " + sampler) + ")");
      return;
    }
    auto m = TransitionModel::Load(model_dir + "/" + file, sampler.empty() ? "" : model_dir + "/" + sampler);
    if (m->TransitionFrames() != t_b) throw motion::Error(model_dir + "/" + file + ": makes " + std::to_string(m->TransitionFrames()) + " frames, not " + std::to_string(t_b));
    meta["models"][T + "/" + key] = file + (sampler.empty() ? "" : " + " + sampler);
    models.emplace_back(key, std::move(m));
  };
  try_load("ainb", AinbVaeFile(t_b), "");
  try_load("ainb_sampler", AinbVaeFile(t_b), SamplerFile(t_b));
  // The ablations, keyed ainb_<variant>.
  for (const std::string variant : kVaeVariants)
    if (variant != "ainb") try_load("ainb_" + variant, AinbVaeFile(t_b, variant), "");
  const std::unique_ptr<RmiModel> rmi = LoadRmi(o, model_dir, t_b, T, meta);
  if (Wanted(o, "wat")) meta["missing"].push_back(T + "/wat (WAT-style predicts from the history alone, without an end context: evaluated in the prediction table)");
  std::vector<motion::TransitionMethod> baselines;
  for (auto m : {motion::TransitionMethod::kInterpolation, motion::TransitionMethod::kInertialization,
                 motion::TransitionMethod::kHardCut, motion::TransitionMethod::kHold})
    if (Wanted(o, motion::TransitionMethodName(m))) baselines.push_back(m);

  // Conditions and the real reference sets.
  std::vector<motion::ClipWindow> conds, train_w;
  for (motion::Split s : motion::SplitsNamed(o.split)) {
    auto w = motion::InbetweenWindows(data, s, kContext, t_b, kContext, o.stride);
    // A mis-timed end context needs its frames in the clip.
    for (const motion::ClipWindow& cw : w)
      if (cw.first + cw.length + o.end_shift <= data.clips[cw.clip_index].clip.FrameCount()) conds.push_back(cw);
  }
  const std::vector<motion::ClipWindow> test_ref = Spread(conds, kRealFeatureCap);
  // The overall setting: conditions evenly spread over the split (its
  // natural mix of turns). Each heading bin: its own spread over the
  // windows of that bin, so rare large turns are not down to a handful.
  auto bin_of = [&](const motion::ClipWindow& w) {
    return HeadingBin(HeadingChangeDeg(data.clips[w.clip_index].clip, w.first + kContext - 1, w.first + kContext + t_b - 1));
  };
  std::vector<std::vector<motion::ClipWindow>> by_bin(HeadingBinNames().size());
  for (const auto& w : conds) by_bin[bin_of(w)].push_back(w);
  struct Condition {
    motion::ClipWindow w;
    bool overall = false, in_bin = false;
  };
  std::map<std::pair<int, int>, Condition> chosen;
  for (const auto& w : Spread(conds, o.max_conditions)) chosen[{w.clip_index, w.first}] = {w, true, false};
  const int per_bin = o.max_conditions > 0 ? std::max(o.max_conditions / 3, 1) : 0;
  for (const auto& bin : by_bin)
    for (const auto& w : Spread(bin, per_bin)) {
      Condition& c = chosen[{w.clip_index, w.first}];
      c.w = w;
      c.in_bin = true;
    }
  std::vector<Condition> cond_list;
  for (const auto& [key, c] : chosen) cond_list.push_back(c);
  conds.clear();
  for (const auto& c : cond_list) conds.push_back(c.w);
  if (conds.empty()) throw motion::Error(data.root + ": no " + T + " in-betweening windows in the " + o.split + " split");
  for (const auto& c : cond_list) meta["styles"].push_back(data.clips[c.w.clip_index].dataset + "/" + data.clips[c.w.clip_index].style);
  // FID references: real transitions of the train split (all, and per
  // heading bin, since a bin's own distribution differs from the whole's)
  // and of the evaluated split (all; a bin where it has enough windows).
  auto truth_of = [&](const motion::ClipWindow& w) { return data.clips[w.clip_index].clip.Slice(w.first + kContext, t_b); };
  const std::vector<motion::ClipWindow> train_all = motion::InbetweenWindows(data, motion::Split::kTrain, kContext, t_b, kContext, 10);
  auto reference = [&](const std::vector<motion::ClipWindow>& windows) {
    std::vector<motion::Clip> truth;
    for (const auto& w : Spread(windows, kRealFeatureCap)) truth.push_back(truth_of(w));
    return std::make_unique<FrechetReference>(RealFeatures(gait_rec, truth));
  };
  const auto real_tr = reference(train_all), real_te = reference(test_ref);
  std::vector<std::vector<motion::ClipWindow>> train_by_bin(HeadingBinNames().size());
  for (const auto& w : train_all) train_by_bin[bin_of(w)].push_back(w);
  std::map<std::string, std::unique_ptr<FrechetReference>> bin_tr, bin_te;
  for (size_t b = 0; b < HeadingBinNames().size(); ++b) {
    const std::string key = T + "_" + HeadingBinNames()[b];
    if (train_by_bin[b].size() >= kMinBinReference) bin_tr[key] = reference(train_by_bin[b]);
    if (by_bin[b].size() >= kMinBinReference) bin_te[key] = reference(by_bin[b]);
  }
  // LaFAN1's position statistics: real training transitions, canonical.
  std::vector<motion::Clip> canon_train;
  for (const auto& w : Spread(train_all, kRealFeatureCap))
    canon_train.push_back(motion::Canonicalize(data.clips[w.clip_index].clip.Slice(w.first, w.length), kContext - 1).Slice(kContext, t_b));
  const PositionStats lafan_stats = PositionStats::Compute(canon_train);

  Table table;
  for (size_t si = 0; si < o.seeds.size(); ++si)
    for (size_t ci = 0; ci < conds.size(); ++ci) {
      if (o.progress) o.progress(SeedStage("in-betweening " + T, si, o.seeds.size()), static_cast<int>(ci), static_cast<int>(conds.size()));
      const motion::ClipWindow& w = conds[ci];
      const motion::DatasetClip& dc = data.clips[w.clip_index];
      const motion::Clip win = dc.clip.Slice(w.first, w.length);
      const motion::Clip before = win.Slice(0, kContext), truth = win.Slice(kContext, t_b);
      const motion::Clip after = dc.clip.Slice(w.first + kContext + t_b + o.end_shift, kContext);
      const int label = static_cast<int>(*dc.gait);
      const std::string bin = T + "_" + HeadingBinNames()[HeadingBin(HeadingChangeDeg(win, kContext - 1, kContext + t_b - 1))];
      std::vector<std::string> settings;
      if (cond_list[ci].overall) settings.push_back(T);
      if (cond_list[ci].in_bin) settings.push_back(bin);
      const motion::Clip truth_canon = motion::Canonicalize(win, kContext - 1);
      const std::vector<float> truth_quats = TransitionQuats(truth_canon, t_b);
      // unreachable: a lock row's out-of-reach share, mean over samples (NaN: no lock).
      auto record_one = [&](const std::string& method, const std::vector<motion::Clip>& samples, double unreachable = NAN) {
        std::vector<std::vector<float>> f;
        const std::vector<int> pred = gait_rec.Classify(Pointers(samples), &f);
        const double ade = AverageDisplacementError(Pointers(samples), truth), apd = AveragePairwiseDistance(Pointers(samples));
        std::vector<JoinedFeet> feet;
        std::vector<double> l2p, l2q;
        NpssTerms npss;
        for (const motion::Clip& s : samples) {
          const motion::Clip whole = motion::ConcatClips({&before, &s, &after}, "window");
          feet.push_back(MeasureJoinedFeet(whole, kContext, kContext + t_b));
          const motion::Clip canon = motion::Canonicalize(whole, kContext - 1);
          l2p.push_back(L2P(canon.Slice(kContext, t_b), truth_canon.Slice(kContext, t_b), lafan_stats));
          const std::vector<float> q = TransitionQuats(canon, t_b);
          l2q.push_back(L2Q(q, truth_quats, t_b));
          const NpssTerms n = Npss(q, truth_quats, t_b, static_cast<int>(q.size() / t_b));
          npss.weighted_emd += n.weighted_emd / samples.size();
          npss.power += n.power / samples.size();
        }
        for (const std::string& setting : settings) {
          EvalCell& cell = table[setting][method];
          const int u = cell.AddUnit(static_cast<int>(ci));
          cell.AddFeatures(u, f, pred, label);
          cell.SetFeet(u, feet);
          EvalCell::Unit& un = cell.At(u);
          un.value[kAde] = ade, un.value[kApd] = apd, un.value[kL2p] = Mean(l2p), un.value[kL2q] = Mean(l2q);
          un.npss_emd = npss.weighted_emd, un.npss_power = npss.power, un.has_npss = true;
          un.value[kUnreachable] = unreachable;
        }
      };
      // Each method as generated and, with --foot-lock, through the foot
      // lock with both contexts fixed (row <method>_lock).
      // contacts: a model's own for each sample's frames (T_b * 4), or empty.
      auto record = [&](const std::string& method, const std::vector<motion::Clip>& samples,
                        const std::vector<std::vector<uint8_t>>& contacts = {}) {
        record_one(method, samples);
        if (!o.foot_lock) return;
        std::vector<motion::Clip> locked;
        std::vector<double> unreachable;
        for (size_t k = 0; k < samples.size(); ++k) {
          const motion::Clip whole = motion::ConcatClips({&before, &samples[k], &after}, "window");
          std::vector<uint8_t> model;
          if (k < contacts.size()) PlaceContacts(model, whole.FrameCount(), kContext, contacts[k]);
          const motion::FootLockResult r =
              motion::LockFeet(whole, kContext, LockContactsWith(whole, model, LockParams(o), o.lock_contacts), LockParams(o), kContext + t_b);
          locked.push_back(r.clip.Slice(kContext, t_b));
          unreachable.push_back(UnreachableShare(r, t_b));
        }
        record_one(LockRowName(method), locked, Mean(unreachable));
      };
      const uint64_t seed = o.seeds[si] * 1000003ull + ci;
      for (const auto& [key, model] : models) {
        const std::vector<motion::Clip> targets(o.samples, after);
        const GeneratedTransitions g = model->Generate(before, targets, *dc.gait, seed, key == "ainb_sampler", true);
        record(key, g.transitions, g.contacts);
      }
      if (rmi) record("rmi", rmi->Generate(before, std::vector<motion::Clip>(o.samples, after), *dc.gait, seed, true));
      if (si > 0) continue;  // the rest is deterministic: measured once
      for (motion::TransitionMethod m : baselines) record(motion::TransitionMethodName(m), {motion::MakeTransition(m, before, after, t_b)});
      if (Wanted(o, "real")) record("real", {truth});
    }
  for (auto& [setting, methods] : table) {
    const bool is_bin = setting != T;
    const FrechetReference* tr = is_bin ? (bin_tr.count(setting) ? bin_tr[setting].get() : nullptr) : real_tr.get();
    const FrechetReference* te = is_bin ? (bin_te.count(setting) ? bin_te[setting].get() : nullptr) : real_te.get();
    result["inbetweening"][setting] = Summaries(methods, setting, tr, te);
  }
}

}  // namespace eval

using namespace eval;

json RunEvaluation(const EvalOptions& o) {
  motion::SplitsNamed(o.split);  // validates before any work
  if (o.samples < 1) throw motion::Error("eval: --samples must be >= 1");
  if (o.seeds.empty()) throw motion::Error("eval: needs at least one seed");
  if (std::abs(o.end_shift) > kMaxEndShift)
    throw motion::Error("eval: --end-shift must be in -" + std::to_string(kMaxEndShift) + ".." + std::to_string(kMaxEndShift));
  const std::string model_dir = o.model_dir.empty() ? DefaultModelDir() : o.model_dir;
  const std::string gait_path = model_dir + "/" + kGaitRecognizerFile, action_path = model_dir + "/" + kActionRecognizerFile;
  for (const std::string& p : {gait_path, action_path}) {
    std::error_code ec;
    if (!std::filesystem::exists(p, ec))
      throw motion::Error(p + ": recogniser missing (train it: ainb train recognizer --kind " +
                          std::string(p == gait_path ? "gait" : "action") + " --out " + p + ")");
  }
  auto gait_rec = Recognizer::Load(gait_path);
  auto action_rec = Recognizer::Load(action_path);
  motion::DatasetOptions dopt;
  dopt.root = o.data_dir;
  const motion::Dataset data = motion::LoadDataset(dopt);
  json result;
  json meta = {{"data", data.root}, {"split", o.split}, {"seeds", o.seeds}, {"samples", o.samples},
               {"diffusion_steps", o.diffusion_steps}, {"ddim_eta", o.ddim_eta}, {"stride", o.stride}, {"max_conditions", o.max_conditions},
               {"end_shift", o.end_shift},
               {"model_dir", model_dir}, {"missing", json::array()}, {"models", json::object()}};
  for (const int t_b : kTransitionLengths) InbetweeningTable(o, data, model_dir, t_b, *gait_rec, result, meta);
  if (o.prediction_table) PredictionTable(o, data, model_dir, *action_rec, result, meta);
  if (nlohmann::json heads = MeasureContactHeads(data, o.split, model_dir); !heads.empty()) result["contact_heads"] = heads;
  std::set<std::string> styles;
  for (const auto& st : meta["styles"]) styles.insert(st.get<std::string>());
  meta["styles"] = styles;
  result["meta"] = meta;
  return result;
}

}  // namespace ainb::ml
