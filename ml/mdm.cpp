#include "ml/mdm.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ml/kernels.h"
#include "ml/predictor.h"
#include "ml/safetensors.h"
#include "motion/contacts.h"
#include "motion/error.h"

namespace ainb::ml {

std::string MdmConfig::ToJson() const {
  nlohmann::ordered_json j = {{"feature_dim", feature_dim}, {"frames", frames}, {"dim", dim}, {"heads", heads},
                              {"layers", layers}, {"ffn", ffn}, {"diffusion_steps", diffusion_steps},
                              {"dropout", dropout}, {"actions", actions},
                              {"null_action", null_action}, {"contact_head", contact_head},
                              {"root_encoding", motion::RootEncodingName(root)}};
  return j.dump();
}

MdmConfig MdmConfig::FromJson(const std::string& text, const std::string& what) {
  MdmConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    c.feature_dim = j.at("feature_dim");
    c.frames = j.at("frames");
    c.dim = j.at("dim");
    c.heads = j.at("heads");
    c.layers = j.at("layers");
    c.ffn = j.at("ffn");
    c.diffusion_steps = j.at("diffusion_steps");
    c.dropout = j.at("dropout");
    c.actions = j.at("actions").get<std::vector<std::string>>();
    c.null_action = j.value("null_action", false);
    c.contact_head = j.value("contact_head", false);
    c.root = motion::RootEncodingFromName(j.value("root_encoding", std::string(motion::RootEncodingName(c.root))), what);
  } catch (const std::exception& e) {
    throw motion::Error(what + ": bad MDM config (" + e.what() + ")");
  }
  if (c.actions.empty() || c.dim % c.heads || c.frames <= 0 || c.diffusion_steps <= 0)
    throw motion::Error(what + ": MDM config has impossible sizes");
  return c;
}

DiffusionSchedule DiffusionSchedule::Cosine(int64_t steps) {
  DiffusionSchedule s;
  s.steps = steps;
  const double off = 0.008, pi = 3.14159265358979323846;
  auto f = [&](double t) {
    const double c = std::cos((t / steps + off) / (1.0 + off) * pi / 2.0);
    return c * c;
  };
  double prev = 1.0;
  for (int64_t i = 0; i < steps; ++i) {
    const double ab = f(i + 1) / f(0);
    const double beta = std::min(1.0 - ab / prev, 0.999);
    s.betas.push_back(beta);
    prev = prev * (1.0 - beta);
    s.alpha_bar.push_back(prev);
  }
  return s;
}

torch::Tensor DiffusionSchedule::QSample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const {
  const torch::Tensor ab =
      torch::tensor(alpha_bar, torch::kDouble).to(x0.device(), torch::kFloat32).index_select(0, t).view({-1, 1, 1});
  return ab.sqrt() * x0 + (1.0 - ab).sqrt() * noise;
}

std::vector<int64_t> DiffusionSchedule::Respaced(int64_t count) const {
  count = std::clamp<int64_t>(count, 1, steps);
  std::vector<int64_t> out;
  for (int64_t k = count - 1; k >= 0; --k) {
    // Evenly spaced over [0, steps - 1], always ending at 0 and starting at steps - 1.
    const double pos = count == 1 ? steps - 1 : static_cast<double>(k) * (steps - 1) / (count - 1);
    out.push_back(static_cast<int64_t>(std::llround(pos)));
  }
  return out;
}

torch::Tensor TimestepEmbedding(const torch::Tensor& t, int64_t dim) {
  const int64_t half = dim / 2;
  const torch::Tensor freqs = torch::exp(-std::log(10000.0) * torch::arange(half, t.options().dtype(torch::kFloat32)) / half);
  const torch::Tensor args = t.to(torch::kFloat32).unsqueeze(1) * freqs.unsqueeze(0);
  return torch::cat({torch::sin(args), torch::cos(args)}, 1);
}

MdmDenoiserImpl::MdmDenoiserImpl(const MdmConfig& c) : config(c) {
  input = register_module("input", torch::nn::Linear(c.feature_dim, c.dim));
  output = register_module("output", torch::nn::Linear(c.dim, c.feature_dim));
  if (c.contact_head) contact_head = register_module(kContactHeadName, torch::nn::Linear(c.dim, motion::kFootSlotCount));
  time_mlp = register_module("time_mlp", Mlp(c.dim, c.dim, c.dim));
  action_embedding = register_module("action_embedding", torch::nn::Embedding(static_cast<int64_t>(c.actions.size()) + (c.null_action ? 1 : 0), c.dim));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < c.layers; ++i) blocks->push_back(EncoderBlock(c.dim, c.heads, c.ffn, c.dropout));
  out_norm = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.dim})));
  // Plain sinusoidal positions (a period longer than the window).
  frame_pe = register_buffer("frame_pe", PeriodicPositionalEncoding(c.frames + 1, c.dim, 1 << 20));
}

torch::Tensor MdmDenoiserImpl::forward(const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& action) {
  return Estimate(x_t, t, action).x0;
}

MdmEstimate MdmDenoiserImpl::Estimate(const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& action) {
  // One prefix token: timestep embedding + action embedding.
  const torch::Tensor prefix = (time_mlp(TimestepEmbedding(t, config.dim)) + action_embedding(action)).unsqueeze(1);
  torch::Tensor x = torch::cat({prefix, Linear(x_t, input->weight, input->bias)}, 1) + frame_pe.unsqueeze(0);
  for (const auto& m : *blocks) x = m->as<EncoderBlock>()->forward(x);
  const torch::Tensor hidden = out_norm(x.narrow(1, 1, config.frames));
  MdmEstimate e;
  e.x0 = Linear(hidden, output->weight, output->bias);
  if (config.contact_head) e.contact_logits = Linear(hidden, contact_head->weight, contact_head->bias);
  return e;
}

double DefaultGuidance(const MdmConfig& c) { return c.null_action ? kDefaultGuidance : 1.0; }

double MdmForwardFlops(const MdmConfig& c, int64_t batch) {
  const double tokens = static_cast<double>(c.frames + 1) * batch;
  const double d = static_cast<double>(c.dim), f = static_cast<double>(c.ffn);
  const double per_layer = tokens * (2.0 * 4.0 * d * d + 2.0 * 2.0 * d * f) + 2.0 * 2.0 * batch * (c.frames + 1.0) * (c.frames + 1.0) * d;
  return c.layers * per_layer + tokens * 2.0 * 2.0 * d * c.feature_dim + batch * 2.0 * 2.0 * d * d;
}

double DdimNoiseStd(double ab, double ab_prev, double eta) {
  return eta * std::sqrt((1.0 - ab_prev) / (1.0 - ab) * (1.0 - ab / ab_prev));
}

torch::Tensor SampleMdm(MdmDenoiser& model, const DiffusionSchedule& s, const std::vector<int64_t>& actions,
                        const MdmSampleOptions& o) {
  torch::NoGradGuard no_grad;
  model->eval();
  const MdmConfig& c = model->config;
  const int64_t B = static_cast<int64_t>(actions.size());
  const bool guided = o.guidance != 1.0;
  if (guided && !c.null_action)
    throw motion::Error("this MDM was trained without a null action: classifier-free guidance needs guidance = 1");
  if (!std::isfinite(o.guidance) || o.guidance < 0.0) throw motion::Error("guidance must be a finite number >= 0");
  if (!(o.eta >= kMinDdimEta && o.eta <= kMaxDdimEta)) {
    char range[64];
    std::snprintf(range, sizeof range, "[%g, %g]", kMinDdimEta, kMaxDdimEta);
    throw motion::Error(std::string("eta must be in ") + range);
  }
  torch::Generator gen = at::detail::createCPUGenerator(o.seed);
  torch::Tensor x = at::randn({B, c.frames, c.feature_dim}, gen, at::TensorOptions().dtype(torch::kFloat32));
  torch::Tensor act = torch::tensor(actions, torch::kLong);
  // Guided: rows [0, B) carry the action, rows [B, 2B) the null action.
  if (guided) act = torch::cat({act, torch::full({B}, static_cast<int64_t>(c.actions.size()), torch::kLong)});
  const int64_t rows = act.size(0);
  const bool full = o.steps >= s.steps;
  const std::vector<int64_t> ts = s.Respaced(o.steps);
  for (size_t k = 0; k < ts.size(); ++k) {
    const int64_t t = ts[k];
    const torch::Tensor xin = guided ? torch::cat({x, x}) : x, tin = torch::full({rows}, t, torch::kLong);
    // Rows are independent: each thread runs the whole denoiser on its share.
    // With a contact head wanted at the last step, its logits ride along as
    // 4 more channels.
    const bool contacts = o.contact_logits && c.contact_head && k + 1 == ts.size();
    torch::Tensor x0 = ParallelRows(rows, [&](int64_t first, int64_t count) {
      if (!contacts) return model->forward(xin.narrow(0, first, count), tin.narrow(0, first, count), act.narrow(0, first, count));
      const MdmEstimate e = model->Estimate(xin.narrow(0, first, count), tin.narrow(0, first, count), act.narrow(0, first, count));
      return torch::cat({e.x0, e.contact_logits}, -1);
    });
    if (contacts) {
      *o.contact_logits = x0.narrow(0, 0, B).narrow(-1, c.feature_dim, motion::kFootSlotCount).contiguous();
      x0 = x0.narrow(-1, 0, c.feature_dim);
    }
    if (guided) {
      const torch::Tensor uncond = x0.narrow(0, B, B);
      x0 = uncond + o.guidance * (x0.narrow(0, 0, B) - uncond);
    }
    if (o.flops) *o.flops += MdmForwardFlops(c, rows);
    const double ab = s.alpha_bar[t];
    if (full) {
      // DDPM posterior q(x_{t-1} | x_t, x0).
      const double ab_prev = t > 0 ? s.alpha_bar[t - 1] : 1.0, beta = s.betas[t];
      const double c0 = std::sqrt(ab_prev) * beta / (1.0 - ab), ct = std::sqrt(1.0 - beta) * (1.0 - ab_prev) / (1.0 - ab);
      x = c0 * x0 + ct * x;
      if (t > 0) {
        const double var = beta * (1.0 - ab_prev) / (1.0 - ab);
        x = x + std::sqrt(var) * at::randn(x.sizes(), gen, x.options());
      }
    } else {
      // DDIM to the next respaced step, with noise of eta's share.
      const double ab_prev = k + 1 < ts.size() ? s.alpha_bar[ts[k + 1]] : 1.0;
      const torch::Tensor eps = (x - std::sqrt(ab) * x0) / std::sqrt(1.0 - ab);
      const double sigma = DdimNoiseStd(ab, ab_prev, o.eta);
      x = std::sqrt(ab_prev) * x0 + std::sqrt(std::max(1.0 - ab_prev - sigma * sigma, 0.0)) * eps;
      if (sigma > 0.0) x = x + sigma * at::randn(x.sizes(), gen, x.options());
    }
    if (o.progress && !o.progress(static_cast<int>(k + 1), static_cast<int>(ts.size()))) throw motion::Cancelled();
  }
  return x;
}

}  // namespace ainb::ml
