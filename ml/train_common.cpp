#include "ml/train_common.h"

#include <cstdio>
#include <filesystem>

#include <torch/torch.h>

#include "ml/runtime.h"
#include "motion/error.h"

namespace ainb::ml {

void BeginTraining(const std::string& command, const std::string& out, int threads, uint64_t seed) {
  if (out.empty()) throw motion::Error(command + ": --out FILE is required");
  const std::filesystem::path dir = std::filesystem::path(out).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw motion::FileError(out, "cannot write: folder '" + dir.string() + "' does not exist");
  SetThreads(threads);
  torch::manual_seed(seed);
}

void TrainingRun::LogEpoch(int epoch_done, int epochs, double loss, int64_t steps) const {
  char line[160];
  std::snprintf(line, sizeof line, "epoch %d/%d loss %.4f (%lld steps, %.0f s)", epoch_done, epochs, loss,
                static_cast<long long>(steps), Seconds());
  Log(line);
}

TrainingRun StartTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                          const std::string& data_dir, std::function<void(const std::string&)> progress) {
  BeginTraining(command, out, threads, seed);
  TrainingRun run;
  run.rng.seed(seed);
  run.progress = std::move(progress);
  motion::DatasetOptions dopt;
  dopt.root = data_dir;
  run.data = motion::LoadDataset(dopt);
  return run;
}

}  // namespace ainb::ml
