#include "ml/ainb_vae.h"

#include <nlohmann/json.hpp>

#include "ml/stance_root.h"
#include "motion/contacts.h"
#include "motion/error.h"

namespace ainb::ml {

std::string VaeConfig::VariantName() const {
  if (decoder == VaeDecoder::kSelfAttention) return "ainb_mhsa";
  return orientation_extractors ? "ainb" : "ainb_no_ofe";
}

std::string VaeConfig::ToJson() const {
  nlohmann::ordered_json j = {{"feature_dim", feature_dim}, {"t_s", t_s}, {"t_b", t_b}, {"t_e", t_e},
                              {"dim", dim}, {"heads", heads}, {"layers", layers}, {"ffn", ffn},
                              {"latent", latent}, {"period", period}, {"gaits", gaits}, {"dropout", dropout},
                              {"decoder", decoder == VaeDecoder::kSelfAttention ? "mhsa" : "owm_cross"},
                              {"orientation_extractors", orientation_extractors},
                              {"root_residual", root_residual}, {"contact_head", contact_head},
                              {"stance_root", stance_root}};
  if (stance_root) {
    j["stance_residual_floor"] = stance_residual_floor;
    j["stance_residual_smoothing"] = stance_residual_smoothing;
  }
  return j.dump();
}

VaeConfig VaeConfig::FromJson(const std::string& text, const std::string& what) {
  VaeConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    c.feature_dim = j.at("feature_dim");
    c.t_s = j.at("t_s");
    c.t_b = j.at("t_b");
    c.t_e = j.at("t_e");
    c.dim = j.at("dim");
    c.heads = j.at("heads");
    c.layers = j.at("layers");
    c.ffn = j.at("ffn");
    c.latent = j.at("latent");
    c.period = j.at("period");
    c.gaits = j.at("gaits");
    c.dropout = j.at("dropout");
    c.decoder = j.at("decoder").get<std::string>() == "mhsa" ? VaeDecoder::kSelfAttention : VaeDecoder::kOwmCrossAttention;
    c.orientation_extractors = j.at("orientation_extractors");
    c.root_residual = j.value("root_residual", false);  // absent in the first shipped models
    c.contact_head = j.value("contact_head", false);
    c.stance_root = j.value("stance_root", false);  // absent before session 30
    c.stance_residual_floor = j.value("stance_residual_floor", c.stance_residual_floor);  // absent before session 33
    c.stance_residual_smoothing = j.value("stance_residual_smoothing", c.stance_residual_smoothing);
  } catch (const std::exception& e) {
    throw motion::Error(what + ": bad VAE config (" + e.what() + ")");
  }
  if (c.dim <= 0 || c.heads <= 0 || c.dim % c.heads || c.t_b <= 0 || c.t_s <= 0 || c.t_e <= 0 || c.latent <= 0)
    throw motion::Error(what + ": VAE config has impossible sizes");
  if (c.stance_root && !c.contact_head) throw motion::Error(what + ": VAE config has a stance root without a contact head");
  if (const std::string problem = c.StanceSettingsProblem(); !problem.empty())
    throw motion::Error(what + ": VAE config: " + problem);
  return c;
}

std::string VaeConfig::StanceSettingsProblem() const {
  if (!(stance_residual_floor >= 0.0 && stance_residual_floor <= kMaxStanceResidualFloor))
    return "stance residual floor must be 0-" + std::to_string(static_cast<int>(kMaxStanceResidualFloor));
  if (stance_residual_smoothing < 0 || stance_residual_smoothing > kMaxStanceResidualSmoothing)
    return "stance residual smoothing must be 0-" + std::to_string(kMaxStanceResidualSmoothing) + " frames";
  return "";
}

ContextEncoderImpl::ContextEncoderImpl(const VaeConfig& c, bool causal_periodic_bias) : config(c), causal(causal_periodic_bias) {
  input = register_module("input", torch::nn::Linear(c.feature_dim, c.dim));
  token = register_parameter("token", torch::randn({1, 1, c.dim}) * 0.02);
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < c.layers; ++i) blocks->push_back(EncoderBlock(c.dim, c.heads, c.ffn, c.dropout));
  out_norm = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.dim})));
}

torch::Tensor ContextEncoderImpl::forward(const torch::Tensor& frames) {
  const int64_t B = frames.size(0), T = frames.size(1);
  torch::Tensor x = input(frames) + PeriodicPositionalEncoding(T, config.dim, config.period).to(frames.device());
  torch::Tensor bias;
  if (causal) {
    // Causal: the summary token goes last so that it can see every frame.
    x = torch::cat({x, token.expand({B, 1, config.dim})}, 1);
    bias = PeriodicCausalBias(config.heads, T, config.period, true).to(frames.device());
  } else {
    x = torch::cat({token.expand({B, 1, config.dim}), x}, 1);
  }
  for (const auto& m : *blocks) x = m->as<EncoderBlock>()->forward(x, bias);
  return out_norm(causal ? x.select(1, T) : x.select(1, 0));
}

AinbVaeImpl::AinbVaeImpl(const VaeConfig& c) : config(c) {
  const int64_t d = c.dim;
  start_encoder = register_module("start_encoder", ContextEncoder(c, false));
  end_encoder = register_module("end_encoder", ContextEncoder(c, false));
  inbetween_encoder = register_module("inbetween_encoder", ContextEncoder(c, true));
  action_encoder = register_module("action_encoder", Mlp(c.gaits, d, d));
  posterior = register_module("posterior", Mlp(4 * d, 2 * d, 2 * c.latent));
  prior = register_module("prior", Mlp(3 * d, 2 * d, 2 * c.latent));
  if (c.decoder == VaeDecoder::kOwmCrossAttention) {
    if (c.orientation_extractors) {
      ofe_start = register_module("ofe_start", Mlp(6, d, d));
      ofe_end = register_module("ofe_end", Mlp(6, d, d));
      offset_regressor = register_module("offset_regressor", Mlp(d, d, d));
    } else {
      offset_regressor = register_module("offset_regressor", Mlp(6, d, d));
    }
    condition_query = register_module("condition_query", torch::nn::Linear(c.latent + 3 * d, d));
  }
  z_token = register_module("z_token", torch::nn::Linear(c.latent, d));
  decoder = register_module("decoder", torch::nn::ModuleList());
  for (int64_t i = 0; i < c.layers; ++i) {
    if (c.decoder == VaeDecoder::kOwmCrossAttention) decoder->push_back(CrossBlock(d, c.heads, c.ffn, c.dropout));
    else decoder->push_back(EncoderBlock(d, c.heads, c.ffn, c.dropout));
  }
  out_norm = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
  output = register_module("output", torch::nn::Linear(d, c.feature_dim));
  if (c.contact_head) contact_head = register_module(kContactHeadName, torch::nn::Linear(d, motion::kFootSlotCount));
  // The decoder's queries must tell every output frame apart: a period
  // shorter than T_b would give frames t and t + period the same query
  // (nothing causal breaks the tie there), so the period is at least T_b.
  query_pe = register_buffer("query_pe", PeriodicPositionalEncoding(c.t_b, d, std::max(c.period, c.t_b)));
}

void AinbVaeImpl::SetFeatureStats(const motion::FeatureStats& stats) {
  feature_mean = torch::tensor(stats.mean);
  feature_std = torch::tensor(stats.std);
}

torch::Tensor AinbVaeImpl::Condition(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait) {
  return torch::cat({start_encoder(start), end_encoder(end), action_encoder(gait)}, -1);
}

std::pair<torch::Tensor, torch::Tensor> AinbVaeImpl::Prior(const torch::Tensor& condition) {
  const auto p = prior(condition).chunk(2, -1);
  return {p[0], p[1].clamp(-10.0, 10.0)};
}

torch::Tensor AinbVaeImpl::Decode(const torch::Tensor& z, const torch::Tensor& condition, const torch::Tensor& start,
                                  const torch::Tensor& end) {
  return DecodeWithContacts(z, condition, start, end).frames;
}

VaeDecoded AinbVaeImpl::DecodeWithContacts(const torch::Tensor& z, const torch::Tensor& condition, const torch::Tensor& start,
                                           const torch::Tensor& end) {
  const int64_t B = z.size(0), d = config.dim;
  const auto parts = condition.split(d, -1);  // F^s, F^e, F^a
  // The condition as tokens: (z, F^a, F^s, F^e).
  const torch::Tensor cond_tokens = torch::stack({z_token(z), parts[2], parts[0], parts[1]}, 1);
  torch::Tensor y;
  if (config.decoder == VaeDecoder::kOwmCrossAttention) {
    // OWM: the orientation change between the last start frame and the
    // first end frame (root 6D = features 0..5) as one offset feature.
    const torch::Tensor o_s = start.select(1, start.size(1) - 1).narrow(-1, 0, 6);
    const torch::Tensor o_e = end.select(1, 0).narrow(-1, 0, 6);
    const torch::Tensor f_o = config.orientation_extractors ? offset_regressor(ofe_end(o_e) - ofe_start(o_s))
                                                            : offset_regressor(o_e - o_s);
    const torch::Tensor f_cat = condition_query(torch::cat({z, parts[2], parts[0], parts[1]}, -1));
    torch::Tensor q = (f_o + f_cat).unsqueeze(1) + query_pe.unsqueeze(0);
    for (const auto& m : *decoder) q = m->as<CrossBlock>()->forward(q, cond_tokens);
    y = q;
  } else {
    torch::Tensor x = torch::cat({cond_tokens, query_pe.unsqueeze(0).expand({B, config.t_b, d})}, 1);
    for (const auto& m : *decoder) x = m->as<EncoderBlock>()->forward(x);
    y = x.narrow(1, 4, config.t_b);
  }
  const torch::Tensor hidden = out_norm(y);
  torch::Tensor out = output(hidden);
  VaeDecoded decoded;
  if (config.contact_head) decoded.contact_logits = contact_head(hidden);
  if (config.root_residual) {
    // The root translation is decoded as an offset from the straight line
    // between the last start and the first end frame (normalisation is one
    // affine map per feature, so the line is the same in normalised units):
    // the joins are met by construction and the network spends itself on
    // the path's shape, speed and the legs.
    const int64_t F = out.size(-1), T = config.t_b;
    const torch::Tensor a = start.select(1, start.size(1) - 1).narrow(-1, F - 3, 3).unsqueeze(1);
    const torch::Tensor b = end.select(1, 0).narrow(-1, F - 3, 3).unsqueeze(1);
    const torch::Tensor u = torch::arange(1, T + 1, out.options()).div(static_cast<double>(T + 1)).view({1, T, 1});
    const torch::Tensor line = a + (b - a) * u;
    out = torch::cat({out.narrow(-1, 0, F - 3), out.narrow(-1, F - 3, 3) + line}, -1);
  }
  if (config.stance_root) {
    // In metres for the FK, and back: the root X/Z the planted feet imply.
    if (!feature_mean.defined()) throw motion::Error("AinB-VAE: a stance root needs the feature statistics (SetFeatureStats)");
    const torch::Tensor mean = feature_mean.to(out.device()), std = feature_std.to(out.device());
    const torch::Tensor last = start.narrow(1, start.size(1) - 1, 1) * std + mean;
    out = (StanceRoot(out * std + mean, last, decoded.contact_logits, StanceRootParamsOf(config)) - mean) / std;
  }
  decoded.frames = out;
  return decoded;
}

VaeOutput AinbVaeImpl::Forward(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& transition,
                               const torch::Tensor& gait) {
  const torch::Tensor cond = Condition(start, end, gait);
  const torch::Tensor f_b = inbetween_encoder(transition);
  const auto post = posterior(torch::cat({cond, f_b}, -1)).chunk(2, -1);
  VaeOutput out;
  out.mu = post[0];
  out.logvar = post[1].clamp(-10.0, 10.0);
  std::tie(out.prior_mu, out.prior_logvar) = Prior(cond);
  const torch::Tensor z = out.mu + torch::randn_like(out.mu) * (0.5 * out.logvar).exp();
  VaeDecoded decoded = DecodeWithContacts(z, cond, start, end);
  out.transition = decoded.frames;
  out.contact_logits = decoded.contact_logits;
  return out;
}

torch::Tensor AinbVaeImpl::Sample(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait,
                                  const torch::Tensor& noise) {
  return SampleWithContacts(start, end, gait, noise).frames;
}

VaeDecoded AinbVaeImpl::SampleWithContacts(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait,
                                           const torch::Tensor& noise) {
  const torch::Tensor cond = Condition(start, end, gait);
  const auto [mu, logvar] = Prior(cond);
  return DecodeWithContacts(mu + noise * (0.5 * logvar).exp(), cond, start, end);
}

VaeLoss ComputeVaeLoss(const VaeOutput& out, const torch::Tensor& target, double w_mse, double w_kl,
                       double root_weight) {
  VaeLoss l;
  const torch::Tensor sq = (out.transition - target).pow(2);
  if (root_weight == 1.0) {
    l.mse = sq.mean();
  } else {
    // Weighted mean over features: the 3 root-translation dims count
    // root_weight times.
    l.mse = (sq * RootWeightedFeatureWeights(target.size(-1), root_weight, target.options())).mean();
  }
  l.kl = GaussianKl(out.mu, out.logvar, out.prior_mu, out.prior_logvar).mean();
  l.total = w_mse * l.mse + w_kl * l.kl;
  return l;
}

}  // namespace ainb::ml
