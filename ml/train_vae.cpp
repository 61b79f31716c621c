#include "ml/train_vae.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/runtime.h"
#include "ml/train_common.h"
#include "ml/torch_fk.h"
#include "ml/windows.h"
#include "ml/safetensors.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/file_util.h"

namespace ainb::ml {
namespace {

std::string Eta(double seconds) {
  char b[32];
  const int s = static_cast<int>(seconds);
  std::snprintf(b, sizeof b, "%dm%02ds", s / 60, s % 60);
  return b;
}

void SaveVae(AinbVae& model, const std::string& path, const VaeConfig& c, const motion::FeatureStats& stats,
             const std::map<std::string, std::string>& extra, bool half) {
  SafetensorsFile f = ModuleToSafetensors(*model, half);
  f.metadata = extra;
  f.metadata["model"] = "ainb_vae";
  f.metadata["config"] = c.ToJson();
  f.metadata["feature_stats"] = stats.ToJson();
  WriteSafetensors(path, f);
}

}  // namespace

VaeTrainReport TrainVae(const VaeTrainOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  BeginTraining("train vae", o.out, o.threads, o.seed);
  std::mt19937_64 rng(o.seed);
  const VaeConfig& c = o.config;
  auto log = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };

  motion::DatasetOptions dopt;
  dopt.root = o.data_dir;
  const motion::Dataset data = motion::LoadDataset(dopt);
  std::vector<motion::ClipWindow> train =
      motion::InbetweenWindows(data, motion::Split::kTrain, c.t_s, c.t_b, c.t_e, o.stride);
  std::vector<motion::ClipWindow> test =
      motion::InbetweenWindows(data, motion::Split::kTest, c.t_s, c.t_b, c.t_e, std::max(o.stride, 10));
  if (train.empty()) throw motion::Error(data.root + ": no gait windows in the train split");
  std::shuffle(train.begin(), train.end(), rng);
  if (o.max_windows > 0 && static_cast<int>(train.size()) > o.max_windows) train.resize(o.max_windows);
  if (test.size() > 2000) test.resize(2000);
  const motion::FeatureStats stats = motion::FeatureStats::Compute(data, train, static_cast<int>(c.t_s - 1));
  // The heading changes the training windows span (last start frame to
  // first end frame): the predictor draws its default turns from this range.
  std::vector<float> turns;
  for (const motion::ClipWindow& w : train) {
    const motion::Clip& clip = data.clips[w.clip_index].clip;
    turns.push_back(std::fabs(motion::WrapAngle(motion::RootHeadingRad(clip, w.first + static_cast<int>(c.t_s + c.t_b)) -
                                                motion::RootHeadingRad(clip, w.first + static_cast<int>(c.t_s) - 1))) *
                    57.29578f);
  }
  std::sort(turns.begin(), turns.end());
  const float turn_p95_deg = turns[std::min(turns.size() - 1, static_cast<size_t>(0.95 * turns.size()))];
  const WindowTensor tw = BuildInbetweenWindows(data, train, stats, c);
  const torch::Tensor stats_mean = torch::tensor(stats.mean), stats_std = torch::tensor(stats.std);
  const WindowTensor vw = test.empty() ? WindowTensor{} : BuildInbetweenWindows(data, test, stats, c);
  log("train vae (" + c.VariantName() + ", T_b=" + std::to_string(c.t_b) + "): " + std::to_string(train.size()) +
      " train windows, " + std::to_string(test.size()) + " test windows from " + std::to_string(data.clips.size()) + " clips");

  AinbVae model(c);
  int start_epoch = 0;
  const std::string ckpt = o.out + ".ckpt";
  std::error_code ec;
  if (o.resume && std::filesystem::exists(ckpt, ec)) {
    const SafetensorsFile f = ReadSafetensors(ckpt);
    LoadModuleTensors(*model, f, ckpt);
    if (auto it = f.metadata.find("epochs_done"); it != f.metadata.end()) start_epoch = std::stoi(it->second);
    log("resumed from " + ckpt + " after epoch " + std::to_string(start_epoch) +
        " (Adam moments restart: they are not stored)");
  }
  torch::optim::Adam opt(model->parameters(), torch::optim::AdamOptions(o.lr));
  const int64_t N = tw.x.size(0), steps_per_epoch = (N + o.batch - 1) / o.batch;
  VaeTrainReport rep;
  rep.windows = static_cast<int>(N);
  auto last_ckpt = Clock::now();
  bool out_of_time = false;
  for (int epoch = start_epoch; epoch < o.epochs && !out_of_time; ++epoch) {
    model->train();
    const torch::Tensor perm = torch::tensor(ShuffledIndices(N, rng), torch::kLong);
    double sum_loss = 0, sum_mse = 0, sum_kl = 0, sum_foot = 0;
    int64_t steps = 0;
    const auto epoch_start = Clock::now();
    for (int64_t s = 0; s < steps_per_epoch; ++s) {
      const torch::Tensor idx = perm.narrow(0, s * o.batch, std::min<int64_t>(o.batch, N - s * o.batch));
      const torch::Tensor x = tw.x.index_select(0, idx), g = tw.gait.index_select(0, idx);
      const torch::Tensor start = x.narrow(1, 0, c.t_s), mid = x.narrow(1, c.t_s, c.t_b), end = x.narrow(1, c.t_s + c.t_b, c.t_e);
      const VaeOutput out = model->Forward(start, end, mid, g);
      const VaeLoss loss = ComputeVaeLoss(out, mid, o.w_mse, o.w_kl, o.w_root);
      torch::Tensor total = loss.total;
      if (o.w_foot > 0.0) {
        // Foot contact on the transition with both seams: the last start
        // frame, the generated frames, the first end frame (in metres).
        const torch::Tensor predicted = torch::cat({start.narrow(1, c.t_s - 1, 1), out.transition, end.narrow(1, 0, 1)}, 1);
        const torch::Tensor real = x.narrow(1, c.t_s - 1, c.t_b + 2);
        torch::Tensor real_positions;
        {
          torch::NoGradGuard ng;
          real_positions = FeaturePositions(real * stats_std + stats_mean, motion::CanonicalSkeleton());
        }
        const torch::Tensor foot =
            FootContactLoss(FeaturePositions(predicted * stats_std + stats_mean, motion::CanonicalSkeleton()), real_positions, 30.0f);
        total = total + o.w_foot * foot;
        sum_foot += foot.item<double>();
      }
      opt.zero_grad();
      total.backward();
      torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
      opt.step();
      sum_loss += total.item<double>();
      sum_mse += loss.mse.item<double>();
      sum_kl += loss.kl.item<double>();
      ++steps;
      ++rep.steps;
      const double elapsed = std::chrono::duration<double>(Clock::now() - epoch_start).count();
      if (s % 20 == 0 || s + 1 == steps_per_epoch) {
        const double its = steps / std::max(elapsed, 1e-9);
        const double eta = ((o.epochs - epoch - 1) * steps_per_epoch + (steps_per_epoch - s - 1)) / std::max(its, 1e-9);
        char line[256];
        std::snprintf(line, sizeof line, "epoch %d/%d step %lld/%lld loss %.4f (mse %.4f kl %.3f) %.1f it/s ETA %s",
                      epoch + 1, o.epochs, static_cast<long long>(s + 1), static_cast<long long>(steps_per_epoch),
                      sum_loss / steps, sum_mse / steps, sum_kl / steps, its, Eta(eta).c_str());
        log(line);
      }
      if (std::chrono::duration<double>(Clock::now() - last_ckpt).count() > o.checkpoint_minutes * 60.0) {
        SaveVae(model, ckpt, c, stats, {{"epochs_done", std::to_string(epoch)}}, false);
        last_ckpt = Clock::now();
      }
      if (o.max_minutes > 0 && std::chrono::duration<double>(Clock::now() - t0).count() > o.max_minutes * 60.0) {
        out_of_time = true;
        break;
      }
    }
    rep.final_loss = sum_loss / std::max<int64_t>(steps, 1);
    rep.final_mse = sum_mse / std::max<int64_t>(steps, 1);
    rep.final_kl = sum_kl / std::max<int64_t>(steps, 1);
    rep.final_foot_m_s = sum_foot / std::max<int64_t>(steps, 1);
    rep.epochs_done = epoch + 1;
    if (!out_of_time) SaveVae(model, ckpt, c, stats, {{"epochs_done", std::to_string(epoch + 1)}}, false);
  }
  // Held-out reconstruction error (posterior z), in normalised units.
  if (vw.x.defined() && vw.x.size(0) > 0) {
    torch::NoGradGuard ng;
    model->eval();
    const torch::Tensor x = vw.x;
    const VaeOutput out = model->Forward(x.narrow(1, 0, c.t_s), x.narrow(1, c.t_s + c.t_b, c.t_e), x.narrow(1, c.t_s, c.t_b), vw.gait);
    rep.test_mse = torch::mse_loss(out.transition, x.narrow(1, c.t_s, c.t_b)).item<double>();
  }
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  char num[64];
  std::map<std::string, std::string> meta = {{"epochs_done", std::to_string(rep.epochs_done)},
                                             {"steps", std::to_string(rep.steps)},
                                             {"train_windows", std::to_string(rep.windows)},
                                             {"seed", std::to_string(o.seed)},
                                             {"command", o.command_line}};
  std::snprintf(num, sizeof num, "%.1f", turn_p95_deg);
  meta["turn_range_deg"] = num;
  std::snprintf(num, sizeof num, "%.6f", rep.final_loss);
  meta["final_loss"] = num;
  SaveVae(model, o.out, c, stats, meta, true);

  // The model card beside the weights.
  std::string foot_text;
  if (o.w_foot > 0.0) {
    char f[256];
    std::snprintf(f, sizeof f, " + %g*foot contact (FK on the canonical skeleton: ankle/toe speed where the real foot is planted, "
                  "last epoch %.1f cm/s)", o.w_foot, 100.0 * rep.final_foot_m_s);
    foot_text = f;
  }
  std::string card = "# AinB-VAE (" + c.VariantName() + ", T_b = " + std::to_string(c.t_b) + ")\n\n";
  char buf[4096];
  std::snprintf(buf, sizeof buf,
                "- Weights: `%s` (safetensors, F16; metadata holds the config and feature statistics)\n"
                "- Architecture: start/end/in-betweening Transformer encoders (dim %lld, %lld heads, %lld layers, FFN %lld, "
                "periodic positional encoding, period %lld; periodic causal bias in the in-betweening encoder), action MLP, "
                "root translation decoded as an offset from the line between the contexts: %s, "
                "posterior and learnable-prior MLPs (latent %lld), %s, output T_b x %lld features\n"
                "- Data: %s, gait clips (Walk/Jog/Run/Step), train split by style (docs/data.md); %d windows of %lld+%lld+%lld "
                "frames at stride %d, canonicalised on the last start frame\n"
                "- Training: Adam lr %g, batch %d, loss %g*MSE + %g*KL (root-translation features weighted x%g in the MSE)%s, seed %llu, %d of %d epoch(s)%s, %lld steps, %.1f min on %d CPU threads\n"
                "- Heading change across the training windows: 95th percentile %.0f deg (the predictor's default turn range)\n"
                "- Final (last epoch means): loss %.4f, MSE %.4f, KL %.3f; test-split reconstruction MSE %.4f (normalised features)\n"
                "- Command: `%s`\n",
                std::filesystem::path(o.out).filename().c_str(), static_cast<long long>(c.dim), static_cast<long long>(c.heads),
                static_cast<long long>(c.layers), static_cast<long long>(c.ffn), static_cast<long long>(c.period),
                c.root_residual ? "yes" : "no",
                static_cast<long long>(c.latent),
                c.decoder == VaeDecoder::kSelfAttention ? "self-attention decoder (ablation w. MHSA)"
                : c.orientation_extractors          ? "orientation-warping module + cross-attention decoder"
                                                    : "OWM without orientation feature extractors (ablation w.o. OFE) + cross-attention decoder",
                static_cast<long long>(c.feature_dim), data.root.c_str(), rep.windows, static_cast<long long>(c.t_s),
                static_cast<long long>(c.t_b), static_cast<long long>(c.t_e), o.stride, o.lr, o.batch, o.w_mse, o.w_kl, o.w_root,
                foot_text.c_str(), static_cast<unsigned long long>(o.seed), rep.epochs_done, o.epochs,
                rep.epochs_done < o.epochs ? " (stopped by --max-minutes)" : "", static_cast<long long>(rep.steps),
                rep.seconds / 60.0, Threads(), turn_p95_deg, rep.final_loss, rep.final_mse, rep.final_kl, rep.test_mse, o.command_line.c_str());
  card += buf;
  card += "\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. 2023), CC BY-NC 4.0: the weights are "
          "derived from it and inherit its non-commercial terms.\n";
  motion::WriteFileAtomic(o.out + ".md", card);
  return rep;
}

}  // namespace ainb::ml
