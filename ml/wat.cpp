#include "ml/wat.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "ml/checkpoint.h"
#include "ml/nn.h"
#include "ml/runtime.h"
#include "ml/safetensors.h"
#include "ml/train_common.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/transitions.h"

namespace ainb::ml {
namespace {

constexpr int kActionDim = 64, kTimeDim = 8;

struct WatConfig {
  int64_t history = 10, transition = 40, target = 60, hidden = 256, latent = 32;
  std::vector<std::string> actions;
  int64_t Future() const { return transition + target; }
  std::string ToJson() const {
    return nlohmann::json{{"history", history}, {"transition", transition}, {"target", target},
                          {"hidden", hidden},   {"latent", latent},         {"actions", actions}}
        .dump();
  }
  static WatConfig FromJson(const std::string& s, const std::string& what) {
    try {
      const auto j = nlohmann::json::parse(s);
      WatConfig c;
      c.history = j.at("history");
      c.transition = j.at("transition");
      c.target = j.at("target");
      c.hidden = j.at("hidden");
      c.latent = j.at("latent");
      c.actions = j.at("actions").get<std::vector<std::string>>();
      if (c.actions.empty() || c.history < 2 || c.Future() < 2 || c.hidden <= 0 || c.latent <= 0) throw std::runtime_error("bad sizes");
      return c;
    } catch (const std::exception& e) {
      throw motion::Error(what + ": bad WAT config (" + e.what() + ")");
    }
  }
};

struct WatNetImpl : torch::nn::Module {
  explicit WatNetImpl(const WatConfig& c) : config(c) {
    const int64_t F = motion::kFeatureDim, H = c.hidden;
    history_encoder = register_module("history_encoder", torch::nn::GRU(torch::nn::GRUOptions(F, H).batch_first(true)));
    future_encoder = register_module("future_encoder", torch::nn::GRU(torch::nn::GRUOptions(F, H).batch_first(true)));
    action = register_module("action", torch::nn::Embedding(static_cast<int64_t>(c.actions.size()), kActionDim));
    posterior = register_module("posterior", Mlp(2 * H + kActionDim, H, 2 * c.latent));
    prior = register_module("prior", Mlp(H + kActionDim, H, 2 * c.latent));
    init_state = register_module("init_state", torch::nn::Linear(H + kActionDim, H));
    decoder = register_module("decoder", torch::nn::GRU(torch::nn::GRUOptions(c.latent + kActionDim + kTimeDim, H).batch_first(true)));
    output = register_module("output", torch::nn::Linear(H, F));
    // Time features of the future frames: sin/cos at 4 frequencies.
    torch::Tensor t = torch::empty({c.Future(), kTimeDim});
    for (int64_t k = 0; k < c.Future(); ++k)
      for (int i = 0; i < kTimeDim / 2; ++i) {
        const double w = M_PI * (1 << i) * (k + 1) / static_cast<double>(c.Future());
        t[k][2 * i] = std::sin(w);
        t[k][2 * i + 1] = std::cos(w);
      }
    time = register_buffer("time", t);
  }
  // History (B, T_h, F) and action ids -> the condition (B, H + A).
  torch::Tensor Condition(const torch::Tensor& hist, const torch::Tensor& actions) {
    const torch::Tensor h = std::get<1>(history_encoder->forward(hist)).select(0, 0);
    return torch::cat({h, action->forward(actions)}, -1);
  }
  std::pair<torch::Tensor, torch::Tensor> Prior(const torch::Tensor& cond) {
    const auto p = prior(cond).chunk(2, -1);
    return {p[0], p[1].clamp(-10.0, 10.0)};
  }
  // z (B, latent) -> the future (B, T_b + T_tar, F) as offsets from the last history frame.
  torch::Tensor Decode(const torch::Tensor& z, const torch::Tensor& cond, const torch::Tensor& hist) {
    const int64_t B = z.size(0), T = config.Future();
    const torch::Tensor a = cond.narrow(-1, config.hidden, kActionDim);
    const torch::Tensor in = torch::cat({torch::cat({z, a}, -1).unsqueeze(1).expand({B, T, config.latent + kActionDim}),
                                         time.unsqueeze(0).expand({B, T, kTimeDim})},
                                        -1);
    const torch::Tensor h0 = torch::tanh(init_state(cond)).unsqueeze(0);
    const torch::Tensor y = std::get<0>(decoder->forward(in, h0));
    return hist.select(1, hist.size(1) - 1).unsqueeze(1) + output(y);
  }
  WatConfig config;
  torch::nn::GRU history_encoder{nullptr}, future_encoder{nullptr}, decoder{nullptr};
  torch::nn::Embedding action{nullptr};
  Mlp posterior{nullptr}, prior{nullptr};
  torch::nn::Linear init_state{nullptr}, output{nullptr};
  torch::Tensor time;
};
TORCH_MODULE(WatNet);

// DCT-II basis rows k >= keep (the high frequencies the prior suppresses).
torch::Tensor HighDct(int64_t T, int keep) {
  const int64_t rows = std::max<int64_t>(T - keep, 0);
  torch::Tensor d = torch::zeros({rows, T});
  for (int64_t k = keep; k < T; ++k)
    for (int64_t n = 0; n < T; ++n) d[k - keep][n] = std::sqrt(2.0 / T) * std::cos(M_PI / T * (n + 0.5) * k);
  return d;
}

class LoadedWat final : public WatModel {
 public:
  explicit LoadedWat(const std::string& path) : net_(nullptr) {
    const SafetensorsFile f = ReadModelFile(path, "ainb_wat", "a WAT-style model file");
    config_ = WatConfig::FromJson(RequiredMetadata(f, "config", path), path);
    stats_ = motion::FeatureStats::FromJson(RequiredMetadata(f, "feature_stats", path), path);
    net_ = WatNet(config_);
    LoadModuleTensors(*net_, f, path);
    net_->eval();
  }
  const std::vector<std::string>& Actions() const override { return config_.actions; }
  int HistoryFrames() const override { return static_cast<int>(config_.history); }
  int TransitionFrames() const override { return static_cast<int>(config_.transition); }
  int TargetFrames() const override { return static_cast<int>(config_.target); }
  std::vector<motion::Clip> Predict(const motion::Clip& history, const std::string& action, int samples, uint64_t seed) override {
    torch::NoGradGuard ng;
    const auto it = std::find(config_.actions.begin(), config_.actions.end(), action);
    if (it == config_.actions.end()) throw motion::Error("WAT: unknown action '" + action + "'");
    const int th = HistoryFrames();
    if (history.FrameCount() < th) throw motion::Error("WAT: the history needs " + std::to_string(th) + " frames");
    std::vector<float> f = motion::EncodeWindow(history, history.FrameCount() - th, th, th - 1);
    stats_.Normalize(f.data(), th);
    const torch::Tensor hist = torch::from_blob(f.data(), {1, th, motion::kFeatureDim}).clone().expand({samples, th, motion::kFeatureDim});
    const torch::Tensor act = torch::full({samples}, static_cast<int64_t>(it - config_.actions.begin()), torch::kLong);
    const torch::Tensor cond = net_->Condition(hist.contiguous(), act);
    const auto [mu, logvar] = net_->Prior(cond);
    torch::Generator gen = at::detail::createCPUGenerator(seed + 0x51ed27ull);
    const torch::Tensor eps = at::randn({samples, config_.latent}, gen, at::TensorOptions().dtype(torch::kFloat32));
    const torch::Tensor y = net_->Decode(mu + eps * (0.5 * logvar).exp(), cond, hist.contiguous()).contiguous();
    const int T = static_cast<int>(config_.Future());
    const int last = history.FrameCount() - 1;
    const float yaw = motion::RootHeadingRad(history, last);
    const glm::vec3 ref = history.RootTranslation(last);
    std::vector<motion::Clip> out;
    for (int s = 0; s < samples; ++s) {
      std::vector<float> v(y[s].data_ptr<float>(), y[s].data_ptr<float>() + y[s].numel());
      stats_.Denormalize(v.data(), T);
      out.push_back(motion::TransformClip(
          motion::DecodeFeatures(v.data(), T, motion::CanonicalSkeleton(), 30.0f).WithSkeleton(history.GetSkeleton()), yaw,
          glm::vec3(ref.x, 0.0f, ref.z)));
    }
    return out;
  }

 private:
  WatConfig config_;
  motion::FeatureStats stats_;
  WatNet net_;
};

}  // namespace

std::unique_ptr<WatModel> WatModel::Load(const std::string& path) { return std::make_unique<LoadedWat>(path); }

WatTrainReport TrainWat(const WatTrainOptions& o) {
  TrainingRun run = StartTraining("train wat", o.out, o.threads, o.seed, o.data_dir, o.progress, o.mirror);
  const motion::Dataset& data = run.data;
  std::mt19937_64& rng = run.rng;
  WatConfig c;
  c.history = o.history_frames;
  c.transition = o.transition_frames;
  c.target = o.target_frames;
  c.hidden = o.hidden;
  c.latent = o.latent;
  c.actions = data.Contents();
  const int th = o.history_frames, T = static_cast<int>(c.Future()), L = th + T;
  std::vector<motion::ClipWindow> train = motion::TargetWindows(data, motion::Split::kTrain, L, o.stride);
  std::vector<motion::ClipWindow> test = motion::TargetWindows(data, motion::Split::kVal, L, std::max(o.stride, 20));
  if (train.empty()) throw motion::Error(data.root + ": no " + std::to_string(L) + "-frame windows in the train split");
  std::shuffle(train.begin(), train.end(), rng);
  if (o.max_windows > 0 && static_cast<int>(train.size()) > o.max_windows) train.resize(o.max_windows);
  if (test.size() > 500) test.resize(500);
  const motion::FeatureStats stats = motion::FeatureStats::Compute(data, train, th - 1);
  auto label_of = [&](int clip) {
    return static_cast<int64_t>(std::find(c.actions.begin(), c.actions.end(), data.clips[clip].content) - c.actions.begin());
  };
  // A window as the model sees it: history of clip a, future of clip b
  // (the same window when a == b; else b's future canonicalised on its
  // first frame and placed one step after a's last history frame).
  auto encode = [&](const motion::ClipWindow& ha, const motion::ClipWindow& fb, float* out) {
    const motion::Clip& ca = data.clips[ha.clip_index].clip;
    if (&ha == &fb) {
      std::vector<float> f = motion::EncodeWindow(ca, ha.first, L, th - 1);
      stats.Normalize(f.data(), L);
      std::copy(f.begin(), f.end(), out);
      return;
    }
    const motion::Clip hist = ca.Slice(ha.first, th);
    const motion::Clip& cb = data.clips[fb.clip_index].clip;
    const motion::Clip fut = motion::Canonicalize(cb.Slice(fb.first + th, T), 0);
    const glm::vec3 p = hist.RootTranslation(th - 1), step = p - hist.RootTranslation(th - 2);
    const motion::Clip placed = motion::TransformClip(fut, motion::RootHeadingRad(hist, th - 1), glm::vec3(p.x + step.x, 0.0f, p.z + step.z));
    const motion::Clip joined = motion::ConcatClips({&hist, &placed}, "re-paired window");
    std::vector<float> f = motion::EncodeWindow(joined, 0, L, th - 1);
    stats.Normalize(f.data(), L);
    std::copy(f.begin(), f.end(), out);
  };
  const int64_t N = static_cast<int64_t>(train.size()), Fd = motion::kFeatureDim;
  torch::Tensor x = torch::empty({N, L, Fd});
  torch::Tensor labels = torch::empty({N}, torch::kLong);
  for (int64_t i = 0; i < N; ++i) {
    encode(train[i], train[i], x.data_ptr<float>() + i * L * Fd);
    labels[i] = label_of(train[i].clip_index);
  }
  run.Log("train wat: " + std::to_string(N) + " windows of " + std::to_string(th) + " + " + std::to_string(T) + " frames, " +
      std::to_string(c.actions.size()) + " actions, " + std::to_string(static_cast<int>(100 * o.repair_fraction)) +
      "% re-paired per batch");
  WatNet net(c);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
  const torch::Tensor high = HighDct(T, o.dct_keep);
  torch::Tensor repaired_mask = torch::ones({1, T, 1});
  repaired_mask.narrow(1, 0, c.transition).zero_();  // no supervision over the invented transition
  auto loss_of = [&](const torch::Tensor& xb, const torch::Tensor& ab, const torch::Tensor& mask, double* rec_out) {
    const torch::Tensor hist = xb.narrow(1, 0, th), fut = xb.narrow(1, th, T);
    const torch::Tensor cond = net->Condition(hist, ab);
    const torch::Tensor hf = std::get<1>(net->future_encoder->forward(fut)).select(0, 0);
    const auto post = net->posterior(torch::cat({cond, hf}, -1)).chunk(2, -1);
    const torch::Tensor mu = post[0], logvar = post[1].clamp(-10.0, 10.0);
    const auto [pmu, plogvar] = net->Prior(cond);
    const torch::Tensor z = mu + torch::randn_like(mu) * (0.5 * logvar).exp();
    const torch::Tensor y = net->Decode(z, cond, hist);
    const torch::Tensor rec = ((y - fut).pow(2) * mask).sum() / (mask.expand_as(y).sum() + 1e-6);
    const torch::Tensor kl = GaussianKl(mu, logvar, pmu, plogvar).mean();
    const torch::Tensor dct = torch::matmul(high.unsqueeze(0), y).pow(2).mean();
    const torch::Tensor h1 = hist.select(1, th - 1), h2 = hist.select(1, th - 2);
    const torch::Tensor last = (y.select(1, 0) - h1 - (h1 - h2)).pow(2).mean();
    if (rec_out) *rec_out = rec.item<double>();
    return o.w_rec * rec + o.w_kl * kl + o.w_dct * dct + o.w_last * last;
  };
  WatTrainReport rep;
  rep.windows = static_cast<int>(N);
  const int64_t steps_per_epoch = (N + o.batch - 1) / o.batch;
  std::uniform_int_distribution<int64_t> pick(0, N - 1);
  std::vector<float> buf(static_cast<size_t>(L) * Fd);
  std::vector<int64_t> order;
  const EpochsDone done = RunEpochs(
      run, o.epochs, steps_per_epoch, o.max_minutes,
      [&] {
        net->train();
        order = ShuffledIndices(N, rng);
      },
      [&](int64_t s) {
        const int64_t B = std::min<int64_t>(o.batch, N - s * o.batch);
        const int64_t R = static_cast<int64_t>(std::lround(B * o.repair_fraction));
        const torch::Tensor idx =
            torch::tensor(std::vector<int64_t>(order.begin() + s * o.batch, order.begin() + s * o.batch + B), torch::kLong);
        torch::Tensor xb = x.index_select(0, idx).clone(), ab = labels.index_select(0, idx).clone();
        torch::Tensor mask = torch::ones({B, T, 1});
        // The first R rows: this history with another window's future (and action).
        for (int64_t r = 0; r < R; ++r) {
          const int64_t other = pick(rng);
          encode(train[order[s * o.batch + r]], train[other], buf.data());
          xb[r].copy_(torch::from_blob(buf.data(), {L, Fd}));
          ab[r] = labels[other];
          mask[r].copy_(repaired_mask[0]);
        }
        return TrainStep(opt, *net, loss_of(xb, ab, mask, nullptr));
      });
  rep.epochs_done = done.epochs_done;
  rep.final_loss = done.final_loss;
  if (!test.empty()) {
    torch::NoGradGuard ng;
    net->eval();
    const int64_t M = static_cast<int64_t>(test.size());
    torch::Tensor tx = torch::empty({M, L, Fd}), tl = torch::empty({M}, torch::kLong);
    for (int64_t i = 0; i < M; ++i) {
      encode(test[i], test[i], tx.data_ptr<float>() + i * L * Fd);
      tl[i] = label_of(test[i].clip_index);
    }
    loss_of(tx, tl, torch::ones({M, T, 1}), &rep.val_rec);
  }
  rep.seconds = run.Seconds();
  SafetensorsFile f = ModuleToSafetensors(*net, true);
  f.metadata = {{"model", "ainb_wat"}, {"config", c.ToJson()}, {"feature_stats", stats.ToJson()},
                {"epochs_done", std::to_string(rep.epochs_done)}, {"command", o.command_line}};
  WriteSafetensors(o.out, f);
  char card[4096];
  std::snprintf(card, sizeof card,
                "# WAT-style transition learning (baseline)\n\n"
                "- Weights: `%s` (safetensors, F16; metadata holds the config, action vocabulary and feature statistics)\n"
                "- Architecture (after Mao et al. 2022): GRU history encoder (hidden %lld) + action embedding -> learned prior; "
                "GRU future encoder -> posterior (latent %lld); GRU decoder over the %lld future frames (%lld transition + "
                "%lld target) with time features, output as offsets from the last history frame\n"
                "- Data: %s, all contents (%zu actions), train split by style%s; %d windows of %d + %d frames (stride %d), "
                "%.0f%% of each batch re-paired (a history with another clip's future and action)\n"
                "- Loss: %g * reconstruction (re-paired windows: only after the %lld transition frames) + %g * KL + %g * "
                "DCT smoothness (coefficients >= %d of the future) + %g * last-frame velocity continuity\n"
                "- Training: Adam lr %g, batch %d, seed %llu, %d of %d epochs, %.1f min on %d CPU threads; final loss %.4f; "
                "validation reconstruction MSE %.4f (normalised, posterior z)\n"
                "- Command: `%s`\n\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. 2023), CC BY-NC 4.0: the "
                "weights are derived from it and inherit its non-commercial terms.\n",
                std::filesystem::path(o.out).filename().c_str(), static_cast<long long>(c.hidden), static_cast<long long>(c.latent),
                static_cast<long long>(c.Future()), static_cast<long long>(c.transition), static_cast<long long>(c.target),
                data.root.c_str(), c.actions.size(), MirrorNote(o.mirror), rep.windows, th, T, o.stride, 100.0 * o.repair_fraction, o.w_rec,
                static_cast<long long>(c.transition), o.w_kl, o.w_dct, o.dct_keep, o.w_last, o.lr, o.batch,
                static_cast<unsigned long long>(o.seed), rep.epochs_done, o.epochs, rep.seconds / 60.0, Threads(),
                rep.final_loss, rep.val_rec, o.command_line.c_str());
  motion::WriteFileAtomic(o.out + ".md", card);
  return rep;
}

}  // namespace ainb::ml
