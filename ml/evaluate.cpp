#include "ml/evaluate.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "ml/metrics.h"
#include "ml/predictor.h"
#include "ml/recognizer.h"
#include "ml/rmi.h"
#include "ml/transition_model.h"
#include "ml/wat.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/transitions.h"

namespace ainb::ml {
namespace {

using nlohmann::json;
constexpr int kContext = 5;           // T_s = T_e of the models
constexpr int kHistoryFrames = 10;    // the prediction table's history
constexpr int kRealFeatureCap = 2000; // real windows per FID reference set

// Everything measured for one method in one setting.
struct Accumulator {
  std::vector<std::vector<float>> features;
  int correct = 0, classified = 0;
  double ade = 0, apd = 0;
  int conditions = 0;
  double sliding = 0, skating = 0;
  int sliding_n = 0;

  void AddSamples(const std::vector<motion::Clip>& clips, const std::vector<std::vector<float>>& f, const std::vector<int>& pred,
                  int label) {
    for (size_t i = 0; i < clips.size(); ++i) {
      features.push_back(f[i]);
      correct += pred[i] == label;
      ++classified;
    }
  }
  void AddSliding(const std::vector<motion::Clip>& transitions) {
    for (const motion::Clip& t : transitions) {
      const motion::SlidingStats s = motion::AnalyzeContacts(t).stats;
      sliding += s.mean_sliding_cm_s;
      skating += s.skating_ratio;
      ++sliding_n;
    }
  }
  json Summary(const FeatureGaussian* real_train, const FeatureGaussian* real_test) const {
    json j = {{"conditions", conditions}};
    if (conditions > 0) {
      j["ade"] = ade / conditions;
      j["apd"] = apd / conditions;
    }
    if (sliding_n > 0) {
      j["sliding_cm_s"] = sliding / sliding_n;
      j["skating_ratio"] = skating / sliding_n;
    }
    if (classified > 0) j["af"] = static_cast<double>(correct) / classified;
    // FID needs enough rows for a covariance worth the name.
    if (features.size() >= 8) {
      const FeatureGaussian g = FeatureGaussian::Fit(features);
      if (real_train) j["fid_tr"] = FrechetDistance(g, *real_train);
      if (real_test) j["fid_te"] = FrechetDistance(g, *real_test);
    }
    return j;
  }
};

// setting -> method -> accumulator.
using Table = std::map<std::string, std::map<std::string, Accumulator>>;

std::vector<motion::Split> SplitsFor(const std::string& split) {
  if (split == "train") return {motion::Split::kTrain};
  if (split == "test") return {motion::Split::kTest};
  if (split == "all") return {motion::Split::kTrain, motion::Split::kTest};
  throw motion::Error("eval: --split must be train, test or all (got '" + split + "')");
}

// At most n items, evenly spread (keeps order; deterministic).
template <typename T>
std::vector<T> Spread(const std::vector<T>& v, int n) {
  if (n <= 0 || static_cast<int>(v.size()) <= n) return v;
  std::vector<T> out;
  for (int i = 0; i < n; ++i) out.push_back(v[static_cast<size_t>(i) * v.size() / n]);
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

// The RMI-style model for t_b (rmi_t<t_b>.safetensors) when --methods wants
// it; otherwise null, with a "missing" entry under `setting` when its file
// is absent.
std::unique_ptr<RmiModel> LoadRmi(const EvalOptions& o, const std::string& model_dir, int t_b, const std::string& setting,
                                  json& meta) {
  if (!Wanted(o, "rmi")) return nullptr;
  const std::string file = "rmi_t" + std::to_string(t_b) + ".safetensors";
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

FeatureGaussian RealFeatures(Recognizer& rec, const std::vector<motion::Clip>& clips) {
  std::vector<std::vector<float>> f;
  rec.Classify(Pointers(clips), &f);
  return FeatureGaussian::Fit(f);
}

float HeadingChangeDeg(const motion::Clip& c, int from, int to) {
  return motion::WrapAngle(motion::RootHeadingRad(c, to) - motion::RootHeadingRad(c, from)) * 57.29578f;
}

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
  const std::string base = "ainb_vae_t" + std::to_string(t_b);
  try_load("ainb", base + ".safetensors", "");
  try_load("ainb_sampler", base + ".safetensors", "ainb_sampler" + std::string(t_b == 40 ? "" : "_t20") + ".safetensors");
  try_load("ainb_mhsa", base + "_mhsa.safetensors", "");
  try_load("ainb_no_ofe", base + "_no_ofe.safetensors", "");
  const std::unique_ptr<RmiModel> rmi = LoadRmi(o, model_dir, t_b, T, meta);
  if (Wanted(o, "wat")) meta["missing"].push_back(T + "/wat (WAT-style predicts from the history alone, without an end context: evaluated in the prediction table)");
  std::vector<motion::TransitionMethod> baselines;
  for (auto m : {motion::TransitionMethod::kInterpolation, motion::TransitionMethod::kInertialization,
                 motion::TransitionMethod::kHardCut, motion::TransitionMethod::kHold})
    if (Wanted(o, motion::TransitionMethodName(m))) baselines.push_back(m);

  // Conditions and the real reference sets.
  std::vector<motion::ClipWindow> conds, train_w;
  for (motion::Split s : SplitsFor(o.split)) {
    auto w = motion::InbetweenWindows(data, s, kContext, t_b, kContext, o.stride);
    conds.insert(conds.end(), w.begin(), w.end());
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
  train_w = Spread(motion::InbetweenWindows(data, motion::Split::kTrain, kContext, t_b, kContext, 10), kRealFeatureCap);
  if (conds.empty()) throw motion::Error(data.root + ": no " + T + " in-betweening windows in the " + o.split + " split");
  auto truth_of = [&](const motion::ClipWindow& w) { return data.clips[w.clip_index].clip.Slice(w.first + kContext, t_b); };
  std::vector<motion::Clip> train_truth, test_truth;
  for (const auto& w : train_w) train_truth.push_back(truth_of(w));
  for (const auto& w : test_ref) test_truth.push_back(truth_of(w));
  const FeatureGaussian real_tr = RealFeatures(gait_rec, train_truth), real_te = RealFeatures(gait_rec, test_truth);

  Table table;
  for (size_t ci = 0; ci < conds.size(); ++ci) {
    if (o.progress) o.progress("in-betweening " + T, static_cast<int>(ci), static_cast<int>(conds.size()));
    const motion::ClipWindow& w = conds[ci];
    const motion::DatasetClip& dc = data.clips[w.clip_index];
    const motion::Clip win = dc.clip.Slice(w.first, w.length);
    const motion::Clip before = win.Slice(0, kContext), truth = win.Slice(kContext, t_b), after = win.Slice(kContext + t_b, kContext);
    const int label = static_cast<int>(*dc.gait);
    const std::string bin = T + "_" + HeadingBinNames()[HeadingBin(HeadingChangeDeg(win, kContext - 1, kContext + t_b - 1))];
    std::vector<std::string> settings;
    if (cond_list[ci].overall) settings.push_back(T);
    if (cond_list[ci].in_bin) settings.push_back(bin);
    auto record = [&](const std::string& method, const std::vector<motion::Clip>& samples) {
      std::vector<std::vector<float>> f;
      const std::vector<int> pred = gait_rec.Classify(Pointers(samples), &f);
      const double ade = AverageDisplacementError(Pointers(samples), truth), apd = AveragePairwiseDistance(Pointers(samples));
      for (const std::string& setting : settings) {
        Accumulator& a = table[setting][method];
        a.AddSamples(samples, f, pred, label);
        a.AddSliding(samples);
        a.ade += ade;
        a.apd += apd;
        ++a.conditions;
      }
    };
    const uint64_t seed = o.seed * 1000003ull + ci;
    for (const auto& [key, model] : models) {
      const std::vector<motion::Clip> targets(o.samples, after);
      record(key, model->Generate(before, targets, *dc.gait, seed, key == "ainb_sampler", true).transitions);
    }
    if (rmi) record("rmi", rmi->Generate(before, std::vector<motion::Clip>(o.samples, after), *dc.gait, seed, true));
    for (motion::TransitionMethod m : baselines) record(motion::TransitionMethodName(m), {motion::MakeTransition(m, before, after, t_b)});
    if (Wanted(o, "real")) record("real", {truth});
  }
  for (auto& [setting, methods] : table)
    for (auto& [method, acc] : methods) result["inbetweening"][setting][method] = acc.Summary(&real_tr, &real_te);
}

// ---- Table 2: action-driven prediction ----
void PredictionTable(const EvalOptions& o, const motion::Dataset& data, const std::string& model_dir, Recognizer& action_rec,
                     json& result, json& meta) {
  std::error_code ec;
  const std::string mdm = model_dir + "/mdm.safetensors", vae = model_dir + "/ainb_vae_t40.safetensors";
  if (!std::filesystem::exists(mdm, ec) || !std::filesystem::exists(vae, ec)) {
    meta["missing"].push_back("prediction (needs mdm.safetensors and ainb_vae_t40.safetensors)");
    return;
  }
  auto predictor = Predictor::Load(mdm, vae);
  meta["guidance"] = std::isnan(o.guidance) ? predictor->DefaultGuidance() : o.guidance;
  const int t_b = predictor->TransitionFrames();
  const std::vector<std::string>& actions = predictor->Actions();
  const std::vector<std::string>& labels = action_rec.Labels();
  // Histories: 10 frames of gait clips of the split; the future action
  // cycles through the vocabulary, the heading change through all bins.
  std::vector<motion::ClipWindow> hist;
  for (motion::Split s : SplitsFor(o.split)) {
    auto w = motion::InbetweenWindows(data, s, kHistoryFrames, 0, 0, 60);
    hist.insert(hist.end(), w.begin(), w.end());
  }
  hist = Spread(hist, o.max_conditions);
  if (hist.empty()) throw motion::Error(data.root + ": no history windows in the " + o.split + " split");
  // Real target windows per action (FID references and ADE candidates).
  const int frames = 60;
  std::vector<motion::Clip> real_train, real_test;
  std::map<std::string, std::vector<motion::Clip>> real_by_action;
  for (const auto& w : Spread(motion::TargetWindows(data, motion::Split::kTrain, frames, 15), kRealFeatureCap))
    real_train.push_back(data.clips[w.clip_index].clip.Slice(w.first, w.length));
  for (motion::Split s : SplitsFor(o.split))
    for (const auto& w : motion::TargetWindows(data, s, frames, 30)) {
      motion::Clip c = motion::Canonicalize(data.clips[w.clip_index].clip.Slice(w.first, w.length), 0);
      real_test.push_back(c);
      real_by_action[data.clips[w.clip_index].content].push_back(std::move(c));
    }
  real_test = Spread(real_test, kRealFeatureCap);
  const FeatureGaussian real_tr = RealFeatures(action_rec, real_train), real_te = RealFeatures(action_rec, real_test);
  const std::vector<std::string> methods = {"ainb", "interp", "inertialization", "hard_cut"};
  // WAT-style predicts the whole future (its own transition and target).
  std::unique_ptr<WatModel> wat;
  if (Wanted(o, "wat")) {
    if (std::filesystem::exists(model_dir + "/wat.safetensors", ec)) {
      wat = WatModel::Load(model_dir + "/wat.safetensors");
      if (wat->TransitionFrames() != t_b) throw motion::Error(model_dir + "/wat.safetensors: its transition length differs from the VAE's");
      meta["models"]["prediction/wat"] = "wat.safetensors";
    } else {
      meta["missing"].push_back("prediction/wat (no wat.safetensors)");
    }
  }
  // RMI-style: its own transitions into the same MDM targets.
  const std::unique_ptr<RmiModel> rmi = LoadRmi(o, model_dir, t_b, "prediction", meta);
  std::vector<std::string> methods_here = methods;
  if (rmi) methods_here.insert(methods_here.begin() + 1, "rmi");
  Table table;
  // The target part alone: its feet (shared MDM targets, WAT's own, real).
  std::map<std::string, Accumulator> target_table;
  std::map<std::string, std::pair<int, int>> per_action;  // action -> (correct, total)
  for (size_t ci = 0; ci < hist.size(); ++ci) {
    if (o.progress) o.progress("prediction", static_cast<int>(ci), static_cast<int>(hist.size()));
    const motion::ClipWindow& w = hist[ci];
    const motion::DatasetClip& dc = data.clips[w.clip_index];
    const motion::Clip history = dc.clip.Slice(w.first, w.length);
    const std::string& action = actions[ci % actions.size()];
    PredictOptions po;
    po.samples = o.samples;
    po.diffusion_steps = o.diffusion_steps;
    po.guidance = o.guidance;
    po.seed = o.seed * 7919ull + ci;
    po.turn_deg = -180.0f + 360.0f * static_cast<float>(std::fmod(ci * 0.6180339887, 1.0));
    const Prediction p = predictor->Predict(history, action, *dc.gait, po);
    const std::string bin = "T" + std::to_string(t_b) + "_" + HeadingBinNames()[HeadingBin(po.turn_deg)];
    // Target part: the same for every method.
    std::vector<motion::Clip> targets, targets_canon;
    for (const auto& s : p.samples) {
      targets.push_back(s.clip.Slice(s.segments[2].first, s.segments[2].count));
      targets_canon.push_back(motion::Canonicalize(targets.back(), 0));
    }
    std::vector<std::vector<float>> f;
    const std::vector<int> pred = action_rec.Classify(Pointers(targets), &f);
    const int label = static_cast<int>(std::find(labels.begin(), labels.end(), action) - labels.begin());
    for (int k : pred) {
      per_action[action].first += k == label;
      per_action[action].second += 1;
    }
    // ADE of the target part: to the closest real motion of the action
    // (there is no single ground-truth future for a re-paired condition).
    const auto& reals = real_by_action[action];
    auto closest_ade = [&](const std::vector<motion::Clip>& canon) {
      double best = NAN;
      for (const auto& r : reals) {
        if (r.FrameCount() != canon[0].FrameCount()) continue;
        const double e = AverageDisplacementError(Pointers(canon), r);
        if (!(best <= e)) best = e;
      }
      return best;
    };
    const double ade = closest_ade(targets_canon);
    // One condition's targets (their feet, spread and recognised action).
    auto add_targets = [&](Accumulator& a, const std::vector<motion::Clip>& clips, const std::vector<std::vector<float>>& features,
                           const std::vector<int>& predicted, double target_ade) {
      a.AddSamples(clips, features, predicted, label);
      a.AddSliding(clips);
      if (std::isfinite(target_ade)) a.ade += target_ade;
      a.apd += AveragePairwiseDistance(Pointers(clips));
      ++a.conditions;
    };
    add_targets(target_table["mdm"], targets, f, pred, ade);
    if (wat) {
      const std::vector<motion::Clip> fut = wat->Predict(history, action, o.samples, po.seed);
      std::vector<motion::Clip> tr, tg, tg_canon;
      for (const auto& future : fut) {
        tr.push_back(future.Slice(0, t_b));
        tg.push_back(future.Slice(t_b, future.FrameCount() - t_b));
        tg_canon.push_back(motion::Canonicalize(tg.back(), 0));
      }
      std::vector<std::vector<float>> wf;
      const std::vector<int> wp = action_rec.Classify(Pointers(tg), &wf);
      const double wade = closest_ade(tg_canon), wapd = AveragePairwiseDistance(Pointers(fut));
      add_targets(target_table["wat"], tg, wf, wp, wade);
      for (const std::string& setting : {"T" + std::to_string(t_b), bin}) {
        Accumulator& a = table[setting]["wat"];
        a.AddSamples(tg, wf, wp, label);
        a.AddSliding(tr);
        if (std::isfinite(wade)) a.ade += wade;
        a.apd += wapd;
        ++a.conditions;
      }
    }
    for (const std::string& m : methods_here) {
      if (!Wanted(o, m)) continue;
      std::vector<motion::Clip> transitions, whole;
      if (m == "rmi") {
        transitions = rmi->Generate(history, targets, *dc.gait, po.seed, true);
      } else {
        for (size_t s = 0; s < p.samples.size(); ++s) {
          const auto& ps = p.samples[s];
          transitions.push_back(m == "ainb" ? ps.clip.Slice(ps.segments[1].first, t_b)
                                            : motion::MakeTransition(motion::ParseTransitionMethod(m), history, targets[s], t_b));
        }
      }
      for (size_t s = 0; s < transitions.size(); ++s) whole.push_back(motion::ConcatClips({&transitions[s], &targets[s]}, "prediction"));
      const double apd = AveragePairwiseDistance(Pointers(whole));
      for (const std::string& setting : {"T" + std::to_string(t_b), bin}) {
        Accumulator& a = table[setting][m];
        a.AddSamples(targets, f, pred, label);
        a.AddSliding(transitions);
        if (std::isfinite(ade)) a.ade += ade;
        a.apd += apd;
        ++a.conditions;
      }
    }
  }
  for (auto& [setting, ms] : table)
    for (auto& [method, acc] : ms) result["prediction"][setting][method] = acc.Summary(&real_tr, &real_te);
  for (const auto& [a, ct] : per_action) result["per_action_af"][a] = static_cast<double>(ct.first) / ct.second;
  // Real target windows of the split, labelled by their content: the
  // recogniser's own accuracy and the feet a generator should approach.
  {
    Accumulator& a = target_table["real"];
    for (const auto& [action_name, clips] : real_by_action) {
      const auto at = std::find(labels.begin(), labels.end(), action_name);
      if (at == labels.end()) continue;
      const std::vector<motion::Clip> some = Spread(clips, 40);
      std::vector<std::vector<float>> rf;
      const std::vector<int> rp = action_rec.Classify(Pointers(some), &rf);
      a.AddSamples(some, rf, rp, static_cast<int>(at - labels.begin()));
      a.AddSliding(some);
    }
  }
  for (auto& [method, acc] : target_table) result["prediction_targets"]["T" + std::to_string(t_b)][method] = acc.Summary(&real_tr, &real_te);
  meta["prediction_conditions"] = hist.size();
}

}  // namespace

json RunEvaluation(const EvalOptions& o) {
  SplitsFor(o.split);  // validates before any work
  if (o.samples < 1) throw motion::Error("eval: --samples must be >= 1");
  const std::string model_dir = o.model_dir.empty() ? DefaultModelDir() : o.model_dir;
  const std::string gait_path = model_dir + "/recognizer_gait.safetensors", action_path = model_dir + "/recognizer_action.safetensors";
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
  json meta = {{"data", data.root}, {"split", o.split}, {"seed", o.seed}, {"samples", o.samples},
               {"diffusion_steps", o.diffusion_steps}, {"stride", o.stride}, {"max_conditions", o.max_conditions},
               {"model_dir", model_dir}, {"missing", json::array()}, {"models", json::object()}};
  for (int t_b : {40, 20}) InbetweeningTable(o, data, model_dir, t_b, *gait_rec, result, meta);
  if (o.prediction_table) PredictionTable(o, data, model_dir, *action_rec, result, meta);
  result["meta"] = meta;
  return result;
}

}  // namespace ainb::ml
