#include "ml/recognizer.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "ml/checkpoint.h"
#include "ml/nn.h"
#include "ml/metrics.h"
#include "ml/runtime.h"
#include "ml/safetensors.h"
#include "ml/train_common.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"

namespace ainb::ml {
namespace {

constexpr int kInputDim = motion::kCanonicalJointCount * 3;

struct RecognizerConfig {
  RecognizerKind kind = RecognizerKind::kAction;
  int64_t hidden = 128, layers = 2, feature_dim = 64;
  std::vector<std::string> labels;

  std::string ToJson() const {
    return nlohmann::json{{"kind", kind == RecognizerKind::kAction ? "action" : "gait"},
                          {"hidden", hidden},
                          {"layers", layers},
                          {"feature_dim", feature_dim},
                          {"labels", labels}}
        .dump();
  }
  static RecognizerConfig FromJson(const std::string& s, const std::string& what) {
    try {
      const auto j = nlohmann::json::parse(s);
      RecognizerConfig c;
      c.kind = j.at("kind").get<std::string>() == "gait" ? RecognizerKind::kGait : RecognizerKind::kAction;
      c.hidden = j.at("hidden");
      c.layers = j.at("layers");
      c.feature_dim = j.at("feature_dim");
      c.labels = j.at("labels").get<std::vector<std::string>>();
      if (c.labels.empty() || c.hidden <= 0 || c.layers <= 0 || c.feature_dim <= 0) throw std::runtime_error("bad sizes");
      return c;
    } catch (const std::exception& e) {
      throw motion::Error(what + ": bad recogniser config (" + e.what() + ")");
    }
  }
};

struct RecognizerNetImpl : torch::nn::Module {
  explicit RecognizerNetImpl(const RecognizerConfig& c)
      : gru(register_module("gru", torch::nn::GRU(torch::nn::GRUOptions(kInputDim, c.hidden).num_layers(c.layers).batch_first(true)))),
        feature(register_module("feature", torch::nn::Linear(c.hidden, c.feature_dim))),
        logits(register_module("logits", torch::nn::Linear(c.feature_dim, static_cast<int64_t>(c.labels.size())))) {}
  // x: (B, T, 72) -> (features (B, F), logits (B, C)). Zero initial state.
  std::pair<torch::Tensor, torch::Tensor> Forward(const torch::Tensor& x) {
    const auto out = std::get<0>(gru->forward(x));
    const torch::Tensor f = torch::relu(feature->forward(out.select(1, out.size(1) - 1)));
    return {f, logits->forward(f)};
  }
  torch::nn::GRU gru;
  torch::nn::Linear feature, logits;
};
TORCH_MODULE(RecognizerNet);

// Batch of equal-length clips' inputs.
torch::Tensor InputBatch(const std::vector<const motion::Clip*>& clips) {
  const int64_t B = static_cast<int64_t>(clips.size()), T = clips[0]->FrameCount();
  torch::Tensor x = torch::empty({B, T, kInputDim});
  for (int64_t b = 0; b < B; ++b) {
    const std::vector<float> v = RecognizerInput(*clips[b]);
    std::copy(v.begin(), v.end(), x.data_ptr<float>() + b * T * kInputDim);
  }
  return x;
}

struct LabelledWindows {
  torch::Tensor x;       // (N, T, 72)
  torch::Tensor labels;  // (N)
};

LabelledWindows BuildWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& w,
                             const std::function<int(const motion::DatasetClip&)>& label) {
  LabelledWindows out;
  if (w.empty()) return out;
  const int64_t N = static_cast<int64_t>(w.size()), T = w[0].length;
  out.x = torch::empty({N, T, kInputDim});
  out.labels = torch::empty({N}, torch::kLong);
  for (int64_t i = 0; i < N; ++i) {
    const motion::DatasetClip& dc = d.clips[w[i].clip_index];
    const std::vector<float> v = RecognizerInput(dc.clip.Slice(w[i].first, w[i].length));
    std::copy(v.begin(), v.end(), out.x.data_ptr<float>() + i * T * kInputDim);
    out.labels[i] = label(dc);
  }
  return out;
}

double Accuracy(RecognizerNet& net, const std::vector<LabelledWindows>& sets) {
  torch::NoGradGuard ng;
  net->eval();
  int64_t right = 0, total = 0;
  for (const LabelledWindows& s : sets) {
    if (!s.x.defined()) continue;
    for (int64_t i = 0; i < s.x.size(0); i += 256) {
      const int64_t n = std::min<int64_t>(256, s.x.size(0) - i);
      const auto pred = net->Forward(s.x.narrow(0, i, n)).second.argmax(1);
      right += pred.eq(s.labels.narrow(0, i, n)).sum().item<int64_t>();
      total += n;
    }
  }
  net->train();
  return total ? static_cast<double>(right) / total : 0.0;
}

class LoadedRecognizer final : public Recognizer {
 public:
  explicit LoadedRecognizer(const std::string& path) : net_(nullptr) {
    const SafetensorsFile f = ReadModelFile(path, "ainb_recognizer", "a recogniser file");
    config_ = RecognizerConfig::FromJson(RequiredMetadata(f, "config", path), path);
    net_ = RecognizerNet(config_);
    LoadModuleTensors(*net_, f, path);
    net_->eval();
  }
  const std::vector<std::string>& Labels() const override { return config_.labels; }
  RecognizerKind Kind() const override { return config_.kind; }
  int FeatureDim() const override { return static_cast<int>(config_.feature_dim); }
  std::vector<int> Classify(const std::vector<const motion::Clip*>& clips, std::vector<std::vector<float>>* features) override {
    torch::NoGradGuard ng;
    std::vector<int> out(clips.size());
    if (features) features->assign(clips.size(), {});
    // Batches of equal length (clips of one evaluation share theirs).
    std::map<int, std::vector<size_t>> by_length;
    for (size_t i = 0; i < clips.size(); ++i) {
      if (clips[i]->FrameCount() < 2) throw motion::Error("recogniser: clips need at least 2 frames");
      by_length[clips[i]->FrameCount()].push_back(i);
    }
    for (const auto& [len, idx] : by_length) {
      for (size_t s = 0; s < idx.size(); s += 256) {
        std::vector<const motion::Clip*> batch;
        for (size_t k = s; k < std::min(idx.size(), s + 256); ++k) batch.push_back(clips[idx[k]]);
        const auto [f, logits] = net_->Forward(InputBatch(batch));
        const torch::Tensor pred = logits.argmax(1);
        for (size_t k = 0; k < batch.size(); ++k) {
          out[idx[s + k]] = static_cast<int>(pred[k].item<int64_t>());
          if (features) {
            const torch::Tensor row = f[k].contiguous();
            (*features)[idx[s + k]].assign(row.data_ptr<float>(), row.data_ptr<float>() + row.numel());
          }
        }
      }
    }
    return out;
  }

 private:
  RecognizerConfig config_;
  RecognizerNet net_;
};

}  // namespace

std::vector<float> RecognizerInput(const motion::Clip& clip) { return JointVectors(motion::Canonicalize(clip, 0)); }

std::unique_ptr<Recognizer> Recognizer::Load(const std::string& path) { return std::make_unique<LoadedRecognizer>(path); }

RecognizerTrainReport TrainRecognizer(const RecognizerTrainOptions& o) {
  TrainingRun run = StartTraining("train recognizer", o.out, o.threads, o.seed, o.data_dir, o.progress, false);
  const motion::Dataset& data = run.data;
  std::mt19937_64& rng = run.rng;
  RecognizerConfig c;
  c.kind = o.kind;
  c.hidden = o.hidden;
  c.layers = o.layers;
  c.feature_dim = o.feature_dim;
  const bool gait = o.kind == RecognizerKind::kGait;
  c.labels = gait ? motion::GaitNames() : data.Contents();
  auto label = [&](const motion::DatasetClip& dc) {
    if (gait) return static_cast<int>(*dc.gait);
    return static_cast<int>(std::find(c.labels.begin(), c.labels.end(), dc.content) - c.labels.begin());
  };
  auto windows = [&](motion::Split split, int length, int stride) {
    std::vector<motion::ClipWindow> w = motion::TargetWindows(data, split, length, stride);
    if (gait) w.erase(std::remove_if(w.begin(), w.end(), [&](const motion::ClipWindow& cw) { return !data.clips[cw.clip_index].gait; }), w.end());
    return w;
  };
  const std::vector<int> lengths = gait ? std::vector<int>{40, 20} : std::vector<int>{60};
  std::vector<LabelledWindows> train_sets, test_sets;
  RecognizerTrainReport rep;
  for (int len : lengths) {
    std::vector<motion::ClipWindow> tr = windows(motion::Split::kTrain, len, o.stride);
    std::shuffle(tr.begin(), tr.end(), rng);
    if (o.max_windows > 0 && static_cast<int>(tr.size()) > o.max_windows) tr.resize(o.max_windows);
    std::vector<motion::ClipWindow> te = windows(motion::Split::kTest, len, std::max(o.stride, 10));
    if (tr.empty()) throw motion::Error(data.root + ": no " + std::to_string(len) + "-frame training windows");
    rep.windows += static_cast<int>(tr.size());
    train_sets.push_back(BuildWindows(data, tr, label));
    test_sets.push_back(BuildWindows(data, te, label));
  }
  run.Log(std::string("train recognizer (") + (gait ? "gait" : "action") + ", " + std::to_string(c.labels.size()) +
      " labels): " + std::to_string(rep.windows) + " training windows");
  RecognizerNet net(c);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.lr));
  // Batches from every length, interleaved in a shuffled order each epoch.
  std::vector<std::pair<int, int64_t>> batches;
  std::vector<torch::Tensor> perms(train_sets.size());
  int64_t batches_per_epoch = 0;
  for (const LabelledWindows& set : train_sets) batches_per_epoch += (set.x.size(0) + o.batch - 1) / o.batch;
  const EpochsDone done = RunEpochs(
      run, o.epochs, batches_per_epoch, o.max_minutes,
      [&] {
        batches.clear();
        for (size_t s = 0; s < train_sets.size(); ++s) {
          const int64_t N = train_sets[s].x.size(0);
          perms[s] = torch::tensor(ShuffledIndices(N, rng), torch::kLong);
          for (int64_t b = 0; b * o.batch < N; ++b) batches.push_back({static_cast<int>(s), b});
        }
        std::shuffle(batches.begin(), batches.end(), rng);
      },
      [&](int64_t k) {
        const auto [s, b] = batches[k];
        const int64_t N = train_sets[s].x.size(0);
        const torch::Tensor idx = perms[s].narrow(0, b * o.batch, std::min<int64_t>(o.batch, N - b * o.batch));
        const auto [f, logits] = net->Forward(train_sets[s].x.index_select(0, idx));
        return TrainStep(opt, *net, torch::nn::functional::cross_entropy(logits, train_sets[s].labels.index_select(0, idx)));
      });
  rep.epochs_done = done.epochs_done;
  rep.final_loss = done.final_loss;
  rep.train_accuracy = Accuracy(net, train_sets);
  rep.test_accuracy = Accuracy(net, test_sets);
  rep.seconds = run.Seconds();
  SafetensorsFile f = ModuleToSafetensors(*net, true);
  char acc[64];
  std::snprintf(acc, sizeof acc, "%.4f", rep.test_accuracy);
  f.metadata = {{"model", "ainb_recognizer"}, {"config", c.ToJson()}, {"test_accuracy", acc},
                {"seed", std::to_string(o.seed)}, {"command", o.command_line}};
  WriteSafetensors(o.out, f);
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "# %s recogniser\n\n"
                "- Weights: `%s` (safetensors, F16; metadata holds the config)\n"
                "- Architecture: GRU (%lld layers, hidden %lld, zero initial state) over per-frame 3D joint positions "
                "(24 joints with root translation, canonicalised on the first frame) -> Linear %lld + ReLU (the FID feature) "
                "-> Linear to %zu logits\n"
                "- Data: %s, %s; %d training windows (stride %d), train split by style (docs/data.md)\n"
                "- Training: Adam lr %g, batch %d, cross-entropy, seed %llu, %d of %d epochs, %.1f min on %d CPU threads; "
                "final loss %.4f\n"
                "- Accuracy on real clips: train %.1f%%, **test %.1f%%**\n"
                "- Command: `%s`\n",
                gait ? "Gait (transition)" : "Action (target)", std::filesystem::path(o.out).filename().c_str(),
                static_cast<long long>(c.layers), static_cast<long long>(c.hidden), static_cast<long long>(c.feature_dim),
                c.labels.size(), data.root.c_str(),
                gait ? "gait clips, 20- and 40-frame windows labelled Walk/Jog/Run/Step"
                     : "every clip, 60-frame windows labelled by content",
                rep.windows, o.stride, o.lr, o.batch, static_cast<unsigned long long>(o.seed), rep.epochs_done, o.epochs,
                rep.seconds / 60.0, Threads(), rep.final_loss, 100.0 * rep.train_accuracy, 100.0 * rep.test_accuracy,
                o.command_line.c_str());
  std::string card = buf;
  card += "\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. 2023), CC BY-NC 4.0: the weights are "
          "derived from it and inherit its non-commercial terms.\n";
  motion::WriteFileAtomic(o.out + ".md", card);
  return rep;
}

}  // namespace ainb::ml
