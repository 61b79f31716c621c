#include "ml/bench_models.h"

#include <algorithm>
#include <chrono>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/mdm.h"
#include "ml/model_loader.h"
#include "ml/nn.h"
#include "ml/train_mdm.h"
#include "ml/predictor.h"
#include "ml/runtime.h"
#include "ml/safetensors.h"
#include "motion/builtin_clip.h"
#include "motion/error.h"
#include "motion/gltf_export.h"
#include "ml/train_steps.h"

namespace ainb::ml {

std::string MdmBenchKey(int samples) { return "mdm_50steps_" + std::to_string(samples) + "samples_ms"; }

namespace {
using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }
}  // namespace

std::map<std::string, std::vector<double>> BenchModels(const ModelBenchOptions& o) {
  const std::string dir = o.model_dir.empty() ? DefaultModelDir() : o.model_dir;
  const std::string mdm_path = dir + "/" + kMdmFile, vae_path = dir + "/" + PredictionVaeFile();
  auto want = [&](const char* k) { return !o.want || o.want(k); };
  std::map<std::string, std::vector<double>> out;
  torch::NoGradGuard ng;
  const int reps = std::max(o.repeats, 1);

  if (want("machine_gemm_gflops"))
    for (int r = 0; r < reps; ++r) out["machine_gemm_gflops"].push_back(MeasureGemmGflops(1024, 3));

  if (want("vae_decode_10_ms")) {
    const ModelFile<VaeConfig> f = ReadModel<VaeConfig>(vae_path);
    const VaeConfig& c = f.config;
    AinbVae vae = BuildModel<AinbVae>(f);
    torch::manual_seed(0);
    const torch::Tensor s = torch::randn({10, c.t_s, c.feature_dim}), e = torch::randn({10, c.t_e, c.feature_dim});
    const torch::Tensor g = torch::zeros({10, c.gaits}).index_fill_(1, torch::tensor({0}, torch::kLong), 1.0);
    const torch::Tensor z = torch::randn({10, c.latent});
    vae->Sample(s, e, g, z);  // warm-up
    for (int r = 0; r < reps; ++r) {
      const auto t = Clock::now();
      vae->Sample(s, e, g, z);
      out["vae_decode_10_ms"].push_back(MsSince(t));
    }
  }
  const bool any_mdm = want("mdm_1000steps_1sample_ms") || want("denoiser_gflops") || want("train_mdm_steps_per_s") ||
                       std::any_of(kMdmBenchSamples.begin(), kMdmBenchSamples.end(),
                                   [&](int n) { return want(MdmBenchKey(n).c_str()); });
  if (any_mdm) {
    const ModelFile<MdmConfig> f = ReadModel<MdmConfig>(mdm_path);
    const MdmConfig& c = f.config;
    MdmDenoiser m = BuildModel<MdmDenoiser>(f);
    const DiffusionSchedule sched = DiffusionSchedule::Cosine(c.diffusion_steps);
    MdmSampleOptions so;
    so.guidance = DefaultGuidance(c);  // what a prediction pays (guided: two batch rows per sample)
    so.eta = kDefaultDdimEta;
    so.steps = 2;
    SampleMdm(m, sched, {0}, so);  // warm-up
    for (const int n : kMdmBenchSamples) {
      const std::string key = MdmBenchKey(n);
      const bool gflops = n == 10 && want("denoiser_gflops");
      if (!want(key.c_str()) && !gflops) continue;
      SampleMdm(m, sched, std::vector<int64_t>(static_cast<size_t>(n), 0), so);  // this batch size's first run
      for (int r = 0; r < reps; ++r) {
        double flops = 0.0;
        so.steps = 50;
        so.seed = r;
        so.flops = &flops;
        const auto t = Clock::now();
        SampleMdm(m, sched, std::vector<int64_t>(static_cast<size_t>(n), 0), so);
        const double ms = MsSince(t);
        if (want(key.c_str())) out[key].push_back(ms);
        if (gflops) out["denoiser_gflops"].push_back(flops / (ms * 1e-3) / 1e9);
      }
      so.steps = 2;
    }
    so.flops = nullptr;
    if (want("mdm_1000steps_1sample_ms")) {
      so.steps = c.diffusion_steps;
      for (int r = 0; r < std::min(reps, 3); ++r) {
        const auto t = Clock::now();
        SampleMdm(m, sched, {0}, so);
        out["mdm_1000steps_1sample_ms"].push_back(MsSince(t));
      }
    }
    if (want("train_mdm_steps_per_s")) {
      // The training step of `ainb train mdm` (its loss with the default
      // options: batch 64, classifier-free dropout, no foot term; AdamW) on
      // random normalised windows.
      torch::AutoGradMode grad(true);
      MdmDenoiser tm(c);
      tm->train();
      const MdmTrainOptions defaults;
      torch::optim::AdamW opt(tm->parameters(), torch::optim::AdamWOptions(defaults.lr).weight_decay(0.0));
      torch::manual_seed(0);
      const int64_t batch = defaults.batch;
      const torch::Tensor x0 = torch::randn({batch, c.frames, c.feature_dim});
      const torch::Tensor labels = torch::randint(0, static_cast<int64_t>(c.actions.size()), {batch}, torch::kLong);
      const FeatureScale scale{torch::zeros({c.feature_dim}), torch::ones({c.feature_dim})};
      const MdmDenoise denoise = [&](const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& a) {
        return tm->Estimate(x_t, t, a);
      };
      auto step = [&] { TrainStep(opt, *tm, MdmTrainingLoss(denoise, c, sched, defaults, scale, x0, labels, true).total); };
      step();  // warm-up
      for (int r = 0; r < reps; ++r) {
        const int steps = 10;
        const auto t = Clock::now();
        for (int k = 0; k < steps; ++k) step();
        out["train_mdm_steps_per_s"].push_back(steps / (MsSince(t) * 1e-3));
      }
    }
  }
  if (want("predict_end_to_end_ms")) {
    const motion::Clip walk = motion::MakeBuiltinWalk();
    const motion::Clip history = walk.Slice(walk.FrameCount() - 10, 10);
    for (int r = 0; r < reps; ++r) {
      const auto t = Clock::now();
      auto p = Predictor::Load(mdm_path, vae_path);
      PredictOptions po;
      po.samples = 10;
      po.seed = r;
      const Prediction pred = p->Predict(history, p->Actions().front(), motion::Gait::kWalk, po);
      std::vector<motion::GltfAnimation> anims;
      for (size_t i = 0; i < pred.samples.size(); ++i) anims.push_back({"sample_" + std::to_string(i), &pred.samples[i].clip, {}});
      motion::WriteGlbFile(o.glb_path, anims);
      out["predict_end_to_end_ms"].push_back(MsSince(t));
    }
  }
  if (want("retransition_10_ms")) {
    // The studio's live target move: 10 samples' targets placed anew, their
    // transitions regenerated (through the sampler when the folder has one)
    // and foot-locked; the prediction itself is made once, untimed.
    const PredictorFiles files = ResolvePredictorFiles(dir, "", "", "");
    auto p = Predictor::Load(files.mdm, files.vae, files.sampler);
    const motion::Clip walk = motion::MakeBuiltinWalk();
    const motion::Clip history = walk.Slice(walk.FrameCount() - 30, 30);
    PredictOptions po;
    po.samples = 10;
    po.seed = 1;
    po.turn_deg = 45.0f;
    const Prediction pred = p->Predict(history, p->Actions().front(), motion::Gait::kWalk, po);
    for (int r = 0; r <= reps; ++r) {  // the first run warms up
      const auto t = Clock::now();
      const motion::TargetPlacement at{45.0f + 5.0f * r, 1.8f};
      std::vector<PredictedSample> placed;
      for (const PredictedSample& s : pred.samples) placed.push_back(WithTargetPlaced(s, at));
      for (PredictedSample& s : p->RetransitionAll(placed, motion::Gait::kWalk, 1001, po)) s.clip = LockSample(s).clip;
      if (r > 0) out["retransition_10_ms"].push_back(MsSince(t));
    }
  }
  return out;
}

}  // namespace ainb::ml
