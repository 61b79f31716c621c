#include "ml/train_sampler.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>

#include "ml/checkpoint.h"
#include "ml/model_loader.h"
#include "ml/runtime.h"
#include "ml/train_common.h"
#include "ml/windows.h"
#include "ml/safetensors.h"
#include "ml/sampler.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::ml {

SamplerTrainReport TrainSampler(const SamplerTrainOptions& o) {
  if (o.vae_path.empty()) throw motion::Error("train sampler: --vae FILE is required");
  BeginTraining("train sampler", o.out, o.threads, o.seed);
  TrainingRun run;
  run.rng.seed(o.seed);
  run.progress = o.progress;
  std::mt19937_64& rng = run.rng;
  const ModelFile<VaeConfig> vae_file = ReadModel<VaeConfig>(o.vae_path);
  const SafetensorsFile& vf = vae_file.file;
  const VaeConfig& vc = vae_file.config;
  const motion::FeatureStats& stats = vae_file.stats;
  AinbVae vae = BuildModel<AinbVae>(vae_file);
  for (auto& p : vae->parameters()) p.set_requires_grad(false);

  motion::Dataset data = LoadTrainingData(o.data_dir);
  MirrorTrainClips(run, data, o.mirror);
  auto build = [&](motion::Split split, int stride, size_t cap) {
    std::vector<motion::ClipWindow> w = motion::InbetweenWindows(data, split, vc.t_s, vc.t_b, vc.t_e, stride);
    std::shuffle(w.begin(), w.end(), rng);
    if (cap && w.size() > cap) w.resize(cap);
    return BuildInbetweenWindows(data, w, stats, vc);
  };
  const WindowTensor train_windows = build(motion::Split::kTrain, o.stride, o.max_windows > 0 ? o.max_windows : 0);
  const WindowTensor val_windows = build(motion::Split::kVal, 20, 256);
  const torch::Tensor &x = train_windows.x, &g_train = train_windows.gait;
  const torch::Tensor &tx = val_windows.x, &g_val = val_windows.gait;
  if (x.size(0) == 0) throw motion::Error(data.root + ": no gait windows in the train split");
  SamplerConfig sc;
  sc.min_distance_scale = o.sigma;
  sc.samples = o.samples;
  DiversitySampler sampler(sc, vc);
  torch::optim::Adam opt(sampler->parameters(), torch::optim::AdamOptions(o.lr));
  const int64_t N = x.size(0), steps_per_epoch = (N + o.batch - 1) / o.batch;
  SamplerTrainReport rep;
  auto split = [&](const torch::Tensor& w) {
    return std::make_tuple(w.narrow(1, 0, vc.t_s), w.narrow(1, vc.t_s + vc.t_b, vc.t_e));
  };
  TrainingCheckpoint ckpt(*sampler, opt, o.out + ".ckpt", o.checkpoint_minutes, o.resume);
  EpochLoop loop = CheckpointedEpochLoop(o, steps_per_epoch, ckpt, {"div", "kl", "min_dist"});
  torch::Tensor perm;
  const EpochsDone done = RunEpochs(
      run, loop, [&] { perm = torch::tensor(ShuffledIndices(N, rng), torch::kLong); },
      [&](int64_t s) {
        const torch::Tensor idx = perm.narrow(0, s * o.batch, std::min<int64_t>(o.batch, N - s * o.batch));
        const torch::Tensor w = x.index_select(0, idx);
        const auto [start, end] = split(w);
        const SamplerLoss l = ComputeSamplerLoss(vae, sampler, start, end, g_train.index_select(0, idx),
                                                 torch::randn({w.size(0), vc.latent}), o.w_div, o.w_kl);
        opt.zero_grad();
        l.total.backward();
        opt.step();
        return StepLosses{l.total.item<double>(), l.diversity.item<double>(), l.kl.item<double>(),
                          l.min_distance.mean().item<double>()};
      });
  rep.epochs_done = done.epochs_done;
  rep.steps = done.steps;
  rep.final_loss = done.final_loss;
  // Held-out check: minimum pairwise distance with the sampler vs. L
  // independent draws from the VAE's prior, on the same conditions.
  {
    torch::NoGradGuard ng;
    const auto [start, end] = split(tx);
    const torch::Tensor cond = vae->Condition(start, end, g_val);
    const torch::Tensor z = sampler(cond, torch::randn({tx.size(0), vc.latent}));
    const int64_t B = tx.size(0), L = sc.samples;
    auto rep_l = [&](const torch::Tensor& t) { return t.repeat_interleave(L, 0); };
    const torch::Tensor ys = vae->Decode(z.reshape({B * L, -1}), rep_l(cond), rep_l(start), rep_l(end)).view({B, L, -1});
    const auto [mu, logvar] = vae->Prior(cond);
    const torch::Tensor zr = rep_l(mu) + torch::randn({B * L, vc.latent}) * rep_l((0.5 * logvar).exp());
    const torch::Tensor yr = vae->Decode(zr, rep_l(cond), rep_l(start), rep_l(end)).view({B, L, -1});
    rep.val_min_distance_sampler = MinPairwiseDistance(ys).mean().item<double>();
    rep.val_min_distance_random = MinPairwiseDistance(yr).mean().item<double>();
  }
  rep.seconds = run.Seconds();
  SafetensorsFile f = ModuleToSafetensors(*sampler, true);
  f.metadata = {{"model", "ainb_sampler"}, {"config", sc.ToJson()}, {"vae", std::filesystem::path(o.vae_path).filename().string()},
                {"vae_fingerprint", TensorFingerprint(vf)}, {"command", o.command_line}};
  WriteSafetensors(o.out, f);
  char buf[4096];
  std::snprintf(buf, sizeof buf,
                "# Diversity sampler for AinB-VAE (DLow-style)\n\n"
                "- Weights: `%s` (safetensors, F16), for `%s` (frozen)\n"
                "- Maps one noise to L = %lld latents z_l = a_l(c) * eps + b_l(c) (diagonal a_l; MLP, hidden %lld, on the "
                "VAE's condition features)\n"
                "- Loss: %g * mean exp(-d_min / %g) (d_min: minimum pairwise distance of the L decoded transitions, "
                "normalised features) + %g * sum_l KL(N(b_l, a_l^2) || learnable prior)\n"
                "- Data: %s, gait clips, train split%s\n"
                "- Training: Adam lr %g, batch %d, seed %llu, %d of %d epoch(s), %lld steps, %.1f min on %d CPU threads\n"
                "- Validation split (256 conditions): mean minimum pairwise distance %.3f with the sampler vs %.3f with L "
                "independent prior draws\n- Command: `%s`\n\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. "
                "2023), CC BY-NC 4.0: the weights are derived from it and inherit its non-commercial terms.\n",
                std::filesystem::path(o.out).filename().c_str(), std::filesystem::path(o.vae_path).filename().c_str(),
                static_cast<long long>(sc.samples), static_cast<long long>(sc.hidden), o.w_div, sc.min_distance_scale, o.w_kl,
                data.root.c_str(), MirrorNote(o.mirror), o.lr, o.batch, static_cast<unsigned long long>(o.seed), rep.epochs_done,
                o.epochs, static_cast<long long>(rep.steps), rep.seconds / 60.0, Threads(), rep.val_min_distance_sampler,
                rep.val_min_distance_random, o.command_line.c_str());
  motion::WriteFileAtomic(o.out + ".md", buf);
  return rep;
}

}  // namespace ainb::ml
