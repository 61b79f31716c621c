#include "ml/sampler.h"

#include <nlohmann/json.hpp>

#include "motion/error.h"

namespace ainb::ml {

std::string SamplerConfig::ToJson() const {
  return nlohmann::json({{"samples", samples}, {"hidden", hidden}, {"min_distance_scale", min_distance_scale}}).dump();
}

SamplerConfig SamplerConfig::FromJson(const std::string& text, const std::string& what) {
  SamplerConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    c.samples = j.at("samples");
    c.hidden = j.at("hidden");
    c.min_distance_scale = j.at("min_distance_scale");
  } catch (const std::exception& e) {
    throw motion::Error(what + ": bad sampler config (" + e.what() + ")");
  }
  if (c.samples < 2 || c.hidden <= 0) throw motion::Error(what + ": sampler config has impossible sizes");
  return c;
}

DiversitySamplerImpl::DiversitySamplerImpl(const SamplerConfig& s, const VaeConfig& vae) : config(s), latent(vae.latent) {
  net = register_module("net", Mlp(3 * vae.dim, s.hidden, s.samples * 2 * vae.latent));
}

torch::Tensor DiversitySamplerImpl::forward(const torch::Tensor& condition, const torch::Tensor& eps, torch::Tensor* mean,
                                            torch::Tensor* log_std) {
  const int64_t B = condition.size(0);
  const torch::Tensor out = net(condition).view({B, config.samples, 2, latent});
  const torch::Tensor b = out.select(2, 0), log_a = out.select(2, 1).clamp(-6.0, 2.0);
  if (mean) *mean = b;
  if (log_std) *log_std = log_a;
  return b + log_a.exp() * eps.unsqueeze(1);
}

torch::Tensor MinPairwiseDistance(const torch::Tensor& x) {
  const int64_t B = x.size(0), L = x.size(1);
  const torch::Tensor flat = x.reshape({B, L, -1});
  torch::Tensor d = torch::cdist(flat, flat);  // (B, L, L)
  d = d + torch::eye(L, x.options()).unsqueeze(0) * 1e9;  // ignore self-pairs
  return std::get<0>(d.view({B, -1}).min(1));
}

SamplerLoss ComputeSamplerLoss(AinbVae& vae, DiversitySampler& sampler, const torch::Tensor& start, const torch::Tensor& end,
                               const torch::Tensor& gait, const torch::Tensor& eps, double w_div, double w_kl) {
  const int64_t B = start.size(0), L = sampler->config.samples;
  torch::Tensor cond, prior_mu, prior_logvar;
  {
    torch::NoGradGuard frozen;  // the VAE's encoders and prior are fixed
    cond = vae->Condition(start, end, gait);
    std::tie(prior_mu, prior_logvar) = vae->Prior(cond);
  }
  torch::Tensor mean, log_std;
  const torch::Tensor z = sampler(cond, eps, &mean, &log_std);  // (B, L, latent)
  // Decode every sample; gradients flow through the frozen decoder into z.
  auto rep = [&](const torch::Tensor& t) { return t.repeat_interleave(L, 0); };
  const torch::Tensor y = vae->Decode(z.reshape({B * L, -1}), rep(cond), rep(start), rep(end)).view({B, L, -1});
  SamplerLoss l;
  l.min_distance = MinPairwiseDistance(y);
  l.diversity = torch::exp(-l.min_distance / sampler->config.min_distance_scale).mean();
  const torch::Tensor kl = GaussianKl(mean, 2.0 * log_std, prior_mu.unsqueeze(1), prior_logvar.unsqueeze(1));  // (B, L)
  l.kl = kl.sum(1).mean();
  l.total = w_div * l.diversity + w_kl * l.kl;
  return l;
}

}  // namespace ainb::ml
