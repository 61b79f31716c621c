#include "ml/transition_model.h"

#include "ml/model_loader.h"

#include <cmath>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/safetensors.h"
#include "ml/sampler.h"
#include "ml/windows.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/transitions.h"

namespace ainb::ml {
struct TransitionModel::Impl {
  VaeConfig config;
  motion::FeatureStats stats;
  AinbVae vae{nullptr};
  DiversitySampler sampler{nullptr};
  float turn_range_deg = NAN;
};

TransitionModel::TransitionModel() : impl_(std::make_unique<Impl>()) {}
TransitionModel::~TransitionModel() = default;

std::unique_ptr<TransitionModel> TransitionModel::Load(const std::string& vae_path, const std::string& sampler_path) {
  std::unique_ptr<TransitionModel> m(new TransitionModel());
  Impl& d = *m->impl_;
  const ModelFile<VaeConfig> model = ReadModel<VaeConfig>(vae_path);
  const SafetensorsFile& vf = model.file;
  d.config = model.config;
  d.stats = model.stats;
  d.vae = BuildModel<AinbVae>(model);
  if (auto it = vf.metadata.find("turn_range_deg"); it != vf.metadata.end()) d.turn_range_deg = std::stof(it->second);
  if (!sampler_path.empty()) {
    const SafetensorsFile sf = ReadModelFile(sampler_path, "ainb_sampler", "a diversity sampler file");
    // A sampler maps noise into one VAE's latent space: refuse another VAE's.
    if (auto it = sf.metadata.find("vae_fingerprint"); it != sf.metadata.end() && it->second != TensorFingerprint(vf))
      throw motion::Error(sampler_path + ": this diversity sampler was trained for another AinB-VAE than " + vae_path +
                          " (retrain it: ainb train sampler --vae " + vae_path + ")");
    d.sampler = DiversitySampler(SamplerConfig::FromJson(RequiredMetadata(sf, "config", sampler_path), sampler_path), d.config);
    LoadModuleTensors(*d.sampler, sf, sampler_path);
    d.sampler->eval();
  }
  return m;
}

int TransitionModel::TransitionFrames() const { return static_cast<int>(impl_->config.t_b); }
int TransitionModel::ContextFrames() const { return static_cast<int>(impl_->config.t_s); }
bool TransitionModel::HasSampler() const { return !impl_->sampler.is_empty(); }
bool TransitionModel::HasContactHead() const { return impl_->config.contact_head; }
std::string TransitionModel::Variant() const { return impl_->config.VariantName(); }
float TransitionModel::TrainingTurnRangeDeg() const { return impl_->turn_range_deg; }

GeneratedTransitions TransitionModel::Generate(const motion::Clip& history, const std::vector<motion::Clip>& targets,
                                               motion::Gait gait, uint64_t seed, bool use_sampler, bool correct_joins) const {
  torch::NoGradGuard no_grad;
  Impl& d = *impl_;  // torch modules' forward is non-const; inference does not change them
  const int t_s = static_cast<int>(d.config.t_s), t_b = static_cast<int>(d.config.t_b), t_e = static_cast<int>(d.config.t_e);
  const int S = static_cast<int>(targets.size());
  if (S == 0) return {};
  if (history.FrameCount() < std::max(t_s, 2))
    throw motion::Error("transition: the history has " + std::to_string(history.FrameCount()) + " frames; the model needs " +
                        std::to_string(std::max(t_s, 2)));
  for (const motion::Clip& t : targets)
    if (t.FrameCount() < std::max(t_e, 2)) throw motion::Error("transition: a target is shorter than the end context");
  std::vector<float> batch_features;
  for (int s = 0; s < S; ++s) AppendTransitionWindow(history, targets[s], t_s, t_b, t_e, d.stats, batch_features);
  const int64_t L = t_s + t_b + t_e;
  const torch::Tensor x = torch::from_blob(batch_features.data(), {S, L, d.config.feature_dim}, torch::kFloat32).clone();
  torch::Tensor gait_hot = torch::zeros({S, d.config.gaits});
  gait_hot.select(1, static_cast<int64_t>(gait)).fill_(1.0f);
  torch::Generator gen = at::detail::createCPUGenerator(seed + 0x9e3779b97f4a7c15ull);
  const torch::Tensor noise = at::randn({S, d.config.latent}, gen, at::TensorOptions().dtype(torch::kFloat32));
  const torch::Tensor start_f = x.narrow(1, 0, t_s), end_f = x.narrow(1, t_s + t_b, t_e);
  VaeDecoded y;
  if (use_sampler && HasSampler()) {
    // DLow: one noise for all samples; sample s takes latent slot s mod L
    // of the sampler's L (each sample has its own condition: its target).
    const torch::Tensor cond = d.vae->Condition(start_f, end_f, gait_hot);
    const int64_t slots = d.sampler->config.samples;
    const torch::Tensor z_all = d.sampler(cond, noise.narrow(0, 0, 1).expand({S, d.config.latent}));  // (S, L, latent)
    std::vector<torch::Tensor> zs;
    for (int s = 0; s < S; ++s) zs.push_back(z_all[s][s % slots]);
    y = d.vae->DecodeWithContacts(torch::stack(zs), cond, start_f, end_f);
  } else {
    y = d.vae->SampleWithContacts(start_f, end_f, gait_hot, noise);
  }
  const torch::Tensor frames = y.frames.contiguous();
  // Back to the world frame.
  GeneratedTransitions out;
  for (int s = 0; s < S; ++s) {
    motion::JoinGaps gaps;
    const torch::Tensor f = frames[s];
    out.transitions.push_back(TransitionToWorld(std::vector<float>(f.data_ptr<float>(), f.data_ptr<float>() + f.numel()),
                                                t_b, history, targets[s], d.stats, correct_joins, &gaps));
    out.raw_gaps.push_back(gaps);
    if (y.contact_logits.defined()) out.contacts.push_back(ContactFlags(y.contact_logits[s]));
  }
  return out;
}

}  // namespace ainb::ml
