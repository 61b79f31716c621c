#include "ml/contact_eval.h"

#include <filesystem>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/contact_head.h"
#include "ml/mdm.h"
#include "ml/model_files.h"
#include "ml/model_loader.h"
#include "ml/predictor.h"
#include "ml/safetensors.h"
#include "ml/windows.h"

namespace ainb::ml {
namespace {

nlohmann::json AgreementJson(const ContactAgreement& a) {
  return {{"accuracy", a.accuracy},
          {"slot_accuracy", {a.slot_accuracy[0], a.slot_accuracy[1], a.slot_accuracy[2], a.slot_accuracy[3]}},
          {"contact_share", a.contact_share},
          {"precision", a.precision},
          {"recall", a.recall},
          {"frames", a.frames}};
}

// Runs fn over rows [k, k + 256) of n and concatenates its (rows, ...) outputs.
template <class Fn>
torch::Tensor Batched(int64_t n, Fn fn) {
  std::vector<torch::Tensor> parts;
  for (int64_t k = 0; k < n; k += 256) parts.push_back(fn(k, std::min<int64_t>(256, n - k)));
  return torch::cat(parts);
}

// The contact head of the AinB-VAE at `path` against the rule on the
// split's real in-betweening windows (its own T_s/T_b/T_e, every 10
// frames); null when the file is absent, has no head or the split no windows.
nlohmann::json MeasureVaeHead(const motion::Dataset& data, const std::string& split, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return nullptr;
  const ModelFile<VaeConfig> f = ReadModel<VaeConfig>(path);
  const VaeConfig& c = f.config;
  if (!c.contact_head) return nullptr;
  std::vector<motion::ClipWindow> w;
  for (motion::Split s : motion::SplitsNamed(split)) {
    const auto part = motion::InbetweenWindows(data, s, c.t_s, c.t_b, c.t_e, 10);
    w.insert(w.end(), part.begin(), part.end());
  }
  if (w.empty()) return nullptr;
  AinbVae vae = BuildModel<AinbVae>(f);
  const WindowTensor x = BuildInbetweenWindows(data, w, f.stats, c);
  torch::manual_seed(1);  // the posterior's z draw
  const torch::Tensor logits = Batched(x.x.size(0), [&](int64_t k, int64_t n) {
    const torch::Tensor b = x.x.narrow(0, k, n);
    return vae->Forward(b.narrow(1, 0, c.t_s), b.narrow(1, c.t_s + c.t_b, c.t_e), b.narrow(1, c.t_s, c.t_b),
                        x.gait.narrow(0, k, n))
        .contact_logits;
  });
  return AgreementJson(MeasureContactAgreement(logits, WindowContacts(data, w, c.t_s, c.t_b)));
}

}  // namespace

nlohmann::json MeasureContactHeads(const motion::Dataset& data, const std::string& split, const std::string& model_dir) {
  torch::NoGradGuard ng;
  nlohmann::json out = nlohmann::json::object();
  std::error_code ec;
  const std::string mdm_path = model_dir + "/" + kMdmFile;
  // Each AinB-VAE (every variant, every transition length) that has a
  // contact head, on its own windows; keyed by its file name's stem.
  for (const int t_b : kTransitionLengths)
    for (const char* variant : kVaeVariants) {
      const std::filesystem::path file = AinbVaeFile(t_b, variant);
      if (nlohmann::json a = MeasureVaeHead(data, split, model_dir + "/" + file.string()); !a.is_null())
        out[file.stem().string()] = std::move(a);
    }
  if (std::filesystem::exists(mdm_path, ec)) {
    const ModelFile<MdmConfig> f = ReadModel<MdmConfig>(mdm_path);
    const MdmConfig& c = f.config;
    std::vector<motion::ClipWindow> w;
    for (motion::Split s : motion::SplitsNamed(split)) {
      const auto part = motion::TargetWindows(data, s, static_cast<int>(c.frames), 30);
      w.insert(w.end(), part.begin(), part.end());
    }
    if (c.contact_head && !w.empty()) {
      MdmDenoiser mdm = BuildModel<MdmDenoiser>(f);
      torch::Tensor labels;
      const torch::Tensor x = BuildTargetWindows(data, w, f.stats, c.actions, labels, c.root);
      // A content outside the vocabulary gets the null action (or the first).
      labels = labels.clamp_max(static_cast<int64_t>(c.actions.size()) - (c.null_action ? 0 : 1));
      const DiffusionSchedule sched = DiffusionSchedule::Cosine(c.diffusion_steps);
      torch::manual_seed(1);  // the t = 0 noise
      const torch::Tensor logits = Batched(x.size(0), [&](int64_t k, int64_t n) {
        const torch::Tensor b = x.narrow(0, k, n), t0 = torch::zeros({n}, torch::kLong);
        return mdm->Estimate(sched.QSample(b, t0, torch::randn_like(b)), t0, labels.narrow(0, k, n)).contact_logits;
      });
      out["mdm"] = AgreementJson(MeasureContactAgreement(logits, WindowContacts(data, w, 0, static_cast<int>(c.frames))));
    }
  }
  return out;
}

}  // namespace ainb::ml
