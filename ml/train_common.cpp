#include "ml/train_common.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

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

void TrainingRun::LogStep(int epoch, int epochs, int64_t step, int64_t steps_per_epoch, double mean_loss,
                          double epoch_seconds) const {
  if (step % 20 != 0 && step + 1 != steps_per_epoch) return;
  const double its = (step + 1) / std::max(epoch_seconds, 1e-9);
  const double eta = ((epochs - epoch - 1) * steps_per_epoch + (steps_per_epoch - step - 1)) / std::max(its, 1e-9);
  char line[200];
  std::snprintf(line, sizeof line, "epoch %d/%d step %lld/%lld loss %.4f %.1f it/s ETA %dm%02ds", epoch + 1, epochs,
                static_cast<long long>(step + 1), static_cast<long long>(steps_per_epoch), mean_loss, its,
                static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  Log(line);
}

std::vector<int64_t> ShuffledIndices(int64_t n, std::mt19937_64& rng) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

EpochsDone RunEpochs(const TrainingRun& run, int epochs, int64_t steps_per_epoch, double max_minutes,
                     const std::function<void()>& begin_epoch, const std::function<double(int64_t)>& step) {
  EpochsDone done;
  for (int epoch = 0; epoch < epochs && !done.out_of_time; ++epoch) {
    begin_epoch();
    const double epoch_start = run.Seconds();
    double sum = 0.0;
    int64_t steps = 0;
    for (int64_t s = 0; s < steps_per_epoch; ++s) {
      sum += step(s);
      ++steps;
      run.LogStep(epoch, epochs, s, steps_per_epoch, sum / steps, run.Seconds() - epoch_start);
      if (run.OutOfTime(max_minutes)) {
        done.out_of_time = true;
        break;
      }
    }
    done.final_loss = sum / std::max<int64_t>(steps, 1);
    done.epochs_done = epoch + 1;
    run.LogEpoch(epoch + 1, epochs, done.final_loss, steps);
  }
  return done;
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
