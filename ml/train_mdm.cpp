#include "ml/train_mdm.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <random>

#include "ml/checkpoint.h"
#include "ml/mdm.h"
#include "ml/runtime.h"
#include "ml/train_common.h"
#include "ml/safetensors.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::ml {
namespace {

torch::Tensor BuildTargets(const motion::Dataset& d, const std::vector<motion::ClipWindow>& w,
                           const motion::FeatureStats& stats, const std::vector<std::string>& actions, torch::Tensor& labels) {
  const int64_t N = static_cast<int64_t>(w.size()), L = w.empty() ? 0 : w[0].length;
  torch::Tensor x = torch::empty({N, L, motion::kFeatureDim});
  labels = torch::empty({N}, torch::kLong);
  for (int64_t i = 0; i < N; ++i) {
    std::vector<float> f = motion::EncodeWindow(d.clips[w[i].clip_index].clip, w[i].first, w[i].length, 0);
    stats.Normalize(f.data(), w[i].length);
    std::copy(f.begin(), f.end(), x.data_ptr<float>() + i * L * motion::kFeatureDim);
    const auto it = std::find(actions.begin(), actions.end(), d.clips[w[i].clip_index].content);
    labels[i] = static_cast<int64_t>(it - actions.begin());
  }
  return x;
}

}  // namespace

MdmTrainReport TrainMdm(const MdmTrainOptions& o) {
  TrainingRun run = StartTraining("train mdm", o.out, o.threads, o.seed, o.data_dir, o.progress);
  const motion::Dataset& data = run.data;
  std::mt19937_64& rng = run.rng;
  MdmConfig c;
  c.frames = o.frames;
  c.dim = o.dim;
  c.heads = o.heads;
  c.layers = o.layers;
  c.ffn = o.ffn;
  c.actions = data.Contents();
  std::vector<motion::ClipWindow> train = motion::TargetWindows(data, motion::Split::kTrain, o.frames, o.stride);
  std::vector<motion::ClipWindow> test = motion::TargetWindows(data, motion::Split::kTest, o.frames, std::max(o.stride, 20));
  if (train.empty()) throw motion::Error(data.root + ": no " + std::to_string(o.frames) + "-frame windows in the train split");
  std::shuffle(train.begin(), train.end(), rng);
  if (o.max_windows > 0 && static_cast<int>(train.size()) > o.max_windows) train.resize(o.max_windows);
  if (test.size() > 1000) test.resize(1000);
  const motion::FeatureStats stats = motion::FeatureStats::Compute(data, train, 0);
  torch::Tensor labels, test_labels;
  const torch::Tensor x = BuildTargets(data, train, stats, c.actions, labels);
  const torch::Tensor tx = test.empty() ? torch::Tensor() : BuildTargets(data, test, stats, c.actions, test_labels);
  run.Log("train mdm: " + std::to_string(train.size()) + " train windows of " + std::to_string(o.frames) + " frames, " +
      std::to_string(c.actions.size()) + " actions");

  const DiffusionSchedule sched = DiffusionSchedule::Cosine(c.diffusion_steps);
  MdmDenoiser model(c);
  torch::optim::AdamW opt(model->parameters(), torch::optim::AdamWOptions(o.lr).weight_decay(0.0));
  const int64_t N = x.size(0), steps_per_epoch = (N + o.batch - 1) / o.batch;
  MdmTrainReport rep;
  rep.windows = static_cast<int>(N);
  bool out_of_time = false;
  auto train_step_loss = [&](const torch::Tensor& x0, const torch::Tensor& a) {
    const torch::Tensor t = torch::randint(0, c.diffusion_steps, {x0.size(0)}, torch::kLong);
    const torch::Tensor noise = torch::randn_like(x0);
    return torch::mse_loss(model->forward(sched.QSample(x0, t, noise), t, a), x0);
  };
  Checkpointer ckpt(*model, o.out + ".ckpt", o.checkpoint_minutes);
  const int start_epoch = ckpt.ResumeIf(o.resume, o.progress);
  for (int epoch = start_epoch; epoch < o.epochs && !out_of_time; ++epoch) {
    model->train();
    const torch::Tensor perm = torch::tensor(ShuffledIndices(N, rng), torch::kLong);
    double sum = 0;
    int64_t steps = 0;
    const auto es = std::chrono::steady_clock::now();
    for (int64_t s = 0; s < steps_per_epoch; ++s) {
      const torch::Tensor idx = perm.narrow(0, s * o.batch, std::min<int64_t>(o.batch, N - s * o.batch));
      const torch::Tensor loss = train_step_loss(x.index_select(0, idx), labels.index_select(0, idx));
      opt.zero_grad();
      loss.backward();
      torch::nn::utils::clip_grad_norm_(model->parameters(), 1.0);
      opt.step();
      sum += loss.item<double>();
      ++steps;
      ++rep.steps;
      if (s % 20 == 0 || s + 1 == steps_per_epoch) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - es).count();
        const double its = steps / std::max(el, 1e-9);
        const double eta = ((o.epochs - epoch - 1) * steps_per_epoch + (steps_per_epoch - s - 1)) / std::max(its, 1e-9);
        char line[200];
        std::snprintf(line, sizeof line, "epoch %d/%d step %lld/%lld loss %.4f %.1f it/s ETA %dm%02ds", epoch + 1, o.epochs,
                      static_cast<long long>(s + 1), static_cast<long long>(steps_per_epoch), sum / steps, its,
                      static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
        run.Log(line);
      }
      ckpt.MaybeSave(epoch);
      if (run.OutOfTime(o.max_minutes)) {
        out_of_time = true;
        break;
      }
    }
    rep.final_loss = sum / std::max<int64_t>(steps, 1);
    rep.epochs_done = epoch + 1;
    if (!out_of_time) ckpt.Save(epoch + 1);
  }
  if (tx.defined() && tx.size(0) > 0) {
    torch::NoGradGuard ng;
    model->eval();
    torch::manual_seed(o.seed + 7);
    rep.test_loss = train_step_loss(tx, test_labels).item<double>();
  }
  rep.seconds = run.Seconds();
  SafetensorsFile f = ModuleToSafetensors(*model, true);
  f.metadata = {{"model", "mdm"}, {"config", c.ToJson()}, {"feature_stats", stats.ToJson()},
                {"epochs_done", std::to_string(rep.epochs_done)}, {"command", o.command_line}};
  WriteSafetensors(o.out, f);
  char buf[4096];
  std::snprintf(buf, sizeof buf,
                "# Action-conditioned MDM\n\n"
                "- Weights: `%s` (safetensors, F16; metadata holds the config, action vocabulary and feature statistics)\n"
                "- Architecture: Transformer encoder denoiser predicting x0 (dim %lld, %lld heads, %lld layers, FFN %lld), one "
                "prefix token = timestep embedding + learned action embedding, sinusoidal positions, cosine schedule with %lld "
                "steps; sampling by full DDPM or DDIM on respaced steps\n"
                "- Data: %s, all contents (%zu actions), train split by style (docs/data.md); %d windows of %d frames at 30 fps, "
                "stride %d, canonicalised on their first frame\n"
                "- Training: AdamW lr %g, batch %d, MSE on x0, seed %llu, %d epoch(s), %lld steps, %.1f min on %d CPU threads\n"
                "- Final: train loss %.4f (last epoch mean), test-split loss %.4f (normalised features, random t)\n"
                "- No foot-contact or velocity loss yet: expect skating in generated targets.\n"
                "- Command: `%s`\n\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. 2023), CC BY-NC 4.0: the "
                "weights are derived from it and inherit its non-commercial terms.\n",
                std::filesystem::path(o.out).filename().c_str(), static_cast<long long>(c.dim), static_cast<long long>(c.heads),
                static_cast<long long>(c.layers), static_cast<long long>(c.ffn), static_cast<long long>(c.diffusion_steps),
                data.root.c_str(), c.actions.size(), rep.windows, o.frames, o.stride, o.lr, o.batch,
                static_cast<unsigned long long>(o.seed), rep.epochs_done, static_cast<long long>(rep.steps),
                rep.seconds / 60.0, Threads(), rep.final_loss, rep.test_loss, o.command_line.c_str());
  motion::WriteFileAtomic(o.out + ".md", buf);
  return rep;
}

}  // namespace ainb::ml
