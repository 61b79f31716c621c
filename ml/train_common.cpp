#include "ml/train_common.h"

#include "motion/mirror.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <torch/torch.h>

#include "ml/checkpoint.h"
#include "ml/runtime.h"
#include "motion/error.h"
#include "motion/training_data.h"

namespace ainb::ml {

void BeginTraining(const std::string& command, const std::string& out, int threads, uint64_t seed, const std::string& device) {
  if (out.empty()) throw motion::Error(command + ": --out FILE is required");
  const std::filesystem::path dir = std::filesystem::path(out).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw motion::FileError(out, "cannot write: folder '" + dir.string() + "' does not exist");
  CheckDevice(device);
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
                          double epoch_seconds, const std::vector<std::pair<std::string, double>>& terms) const {
  if (step % 20 != 0 && step + 1 != steps_per_epoch) return;
  const double its = (step + 1) / std::max(epoch_seconds, 1e-9);
  const double eta = ((epochs - epoch - 1) * steps_per_epoch + (steps_per_epoch - step - 1)) / std::max(its, 1e-9);
  std::string term_text;
  char num[64];
  for (const auto& [name, value] : terms) {
    std::snprintf(num, sizeof num, "%s%s %.4g", term_text.empty() ? " (" : " ", name.c_str(), value);
    term_text += num;
  }
  if (!term_text.empty()) term_text += ")";
  char line[400];
  std::snprintf(line, sizeof line, "epoch %d/%d step %lld/%lld loss %.4f%s %.1f it/s ETA %dm%02ds", epoch + 1, epochs,
                static_cast<long long>(step + 1), static_cast<long long>(steps_per_epoch), mean_loss, term_text.c_str(), its,
                static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  Log(line);
}

std::vector<int64_t> ShuffledIndices(int64_t n, std::mt19937_64& rng) {
  std::vector<int64_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

namespace {
std::string RngText(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}
}  // namespace

EpochsDone RunEpochs(TrainingRun& run, const EpochLoop& loop, const std::function<void()>& begin_epoch,
                     const std::function<StepLosses(int64_t)>& step) {
  const size_t n_terms = loop.term_names.size() + 1;
  EpochsDone done;
  std::optional<TrainingPosition> resumed = loop.checkpoint ? loop.checkpoint->Load() : std::nullopt;
  if (resumed) {
    std::istringstream s(resumed->epoch_rng);
    s >> run.rng;
    if (!s || resumed->sums.size() != n_terms)
      throw motion::Error(loop.checkpoint->Path() + ": checkpoint does not fit this training command");
    done.epochs_done = resumed->epoch;
    run.Log("resumed from " + loop.checkpoint->Path() + " after epoch " + std::to_string(resumed->epoch) +
            (resumed->step > 0 ? " step " + std::to_string(resumed->step) : ""));
  }
  for (int epoch = resumed ? resumed->epoch : 0; epoch < loop.epochs && !done.stopped_early; ++epoch) {
    TrainingPosition at;
    at.epoch = epoch;
    at.epoch_rng = RngText(run.rng);
    begin_epoch();
    at.sums.assign(n_terms, 0.0);
    if (resumed && resumed->epoch == epoch) {
      // Load() restored torch's generator as it was after these steps; the
      // set-up above drew only from run.rng, as in the interrupted run.
      at.step = resumed->step;
      at.sums = resumed->sums;
    }
    const double epoch_start = run.Seconds();
    while (at.step < loop.steps_per_epoch) {
      const StepLosses l = step(at.step);
      if (l.size() != n_terms) throw std::logic_error("RunEpochs: a step returned the wrong number of losses");
      for (size_t k = 0; k < n_terms; ++k) at.sums[k] += l[k];
      ++at.step;
      ++done.steps;
      if ((at.step - 1) % 20 == 0 || at.step == loop.steps_per_epoch) {  // LogStep's cadence: no work on other steps
        std::vector<std::pair<std::string, double>> terms;
        for (size_t k = 1; k < n_terms; ++k) terms.emplace_back(loop.term_names[k - 1], at.sums[k] / at.step);
        run.LogStep(epoch, loop.epochs, at.step - 1, loop.steps_per_epoch, at.sums[0] / at.step,
                    run.Seconds() - epoch_start, terms);
      }
      if (run.OutOfTime(loop.max_minutes) || (loop.max_steps > 0 && done.steps >= loop.max_steps)) {
        done.stopped_early = at.step < loop.steps_per_epoch || epoch + 1 < loop.epochs;
        break;
      }
      if (loop.checkpoint && loop.checkpoint->Due() && at.step < loop.steps_per_epoch) loop.checkpoint->Save(at);
    }
    const int64_t steps = std::max<int64_t>(at.step, 1);
    done.final_loss = at.sums[0] / steps;
    done.final_terms.clear();
    for (size_t k = 1; k < n_terms; ++k) done.final_terms.push_back(at.sums[k] / steps);
    done.epochs_done = epoch + 1;
    if (at.step >= loop.steps_per_epoch) {
      run.LogEpoch(epoch + 1, loop.epochs, done.final_loss, at.step);
      if (loop.checkpoint) {
        TrainingPosition next;
        next.epoch = epoch + 1;
        next.epoch_rng = RngText(run.rng);
        next.sums.assign(n_terms, 0.0);
        loop.checkpoint->Save(next);
      }
    } else if (loop.checkpoint) {
      loop.checkpoint->Save(at);  // stopped inside the epoch: continue from here
    }
  }
  return done;
}

EpochsDone RunEpochs(TrainingRun& run, int epochs, int64_t steps_per_epoch, double max_minutes,
                     const std::function<void()>& begin_epoch, const std::function<double(int64_t)>& step) {
  EpochLoop loop;
  loop.epochs = epochs;
  loop.steps_per_epoch = steps_per_epoch;
  loop.max_minutes = max_minutes;
  return RunEpochs(run, loop, begin_epoch, [&](int64_t s) { return StepLosses{step(s)}; });
}

motion::Dataset LoadTrainingData(const std::string& data_dir) {
  std::error_code ec;
  if (!data_dir.empty() && std::filesystem::is_regular_file(data_dir, ec)) return motion::ReadTrainingData(data_dir);
  motion::DatasetOptions o;
  o.root = data_dir;
  return motion::LoadDataset(o);
}

TrainingRun StartTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                          const std::string& data_dir, std::function<void(const std::string&)> progress,
                          bool mirror_train, const std::string& device) {
  BeginTraining(command, out, threads, seed, device);
  TrainingRun run;
  run.rng.seed(seed);
  run.progress = std::move(progress);
  run.data = LoadTrainingData(data_dir);
  MirrorTrainClips(run, run.data, mirror_train);
  return run;
}

const char* MirrorNote(bool mirror) { return mirror ? " with left-right mirrored copies of every train clip" : ""; }

void MirrorTrainClips(TrainingRun& run, motion::Dataset& data, bool mirror) {
  if (!mirror) return;
  const int added = motion::AppendMirroredClips(data, motion::Split::kTrain);
  run.Log("mirrored " + std::to_string(added) + " train clips (left-right) into the training data");
}

}  // namespace ainb::ml
