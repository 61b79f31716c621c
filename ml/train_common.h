// Set-up shared by the training commands. ml-internal.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "ml/runtime.h"
#include "motion/dataset.h"

namespace ainb::ml {

// Checks that `out`'s folder exists (motion::Error naming `out` otherwise)
// and that the device can be used (ml::CheckDevice), sets the thread count
// and seeds torch, so a run fails before any work.
void BeginTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                   const std::string& device = kDefaultDevice);

// A training run's shared state: its clock, seeded generator, the data and
// the progress sink.
struct TrainingRun {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mt19937_64 rng;
  motion::Dataset data;
  std::function<void(const std::string&)> progress;

  void Log(const std::string& line) const {
    if (progress) progress(line);
  }
  double Seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
  // "epoch k/n loss L (S steps, T s)".
  void LogEpoch(int epoch_done, int epochs, double loss, int64_t steps) const;
  // "epoch e/n step s/S loss L R it/s ETA 3m05s" (every 20 steps and at the
  // epoch's last): epoch is 0-based, step 0-based, epoch_seconds since the
  // epoch began; the ETA assumes every epoch is as fast as this one so far.
  // terms: (name, epoch mean) pairs printed after the loss as "(name v ...)".
  void LogStep(int epoch, int epochs, int64_t step, int64_t steps_per_epoch, double mean_loss, double epoch_seconds,
               const std::vector<std::pair<std::string, double>>& terms = {}) const;
  // max_minutes <= 0: never.
  bool OutOfTime(double max_minutes) const { return max_minutes > 0 && Seconds() > max_minutes * 60.0; }
};

// 0, 1, ..., n - 1 in a random order drawn from rng.
std::vector<int64_t> ShuffledIndices(int64_t n, std::mt19937_64& rng);

class TrainingCheckpoint;

// Losses of one optimisation step: the total first, then the terms named in
// EpochLoop::term_names, in that order.
using StepLosses = std::vector<double>;

struct EpochLoop {
  int epochs = 1;
  int64_t steps_per_epoch = 0;
  double max_minutes = 0.0;  // > 0: stop at a step boundary once this long has passed since the run began
  int64_t max_steps = 0;     // > 0: stop after this many steps of this invocation
  std::vector<std::string> term_names;       // extra loss terms, averaged in the progress lines
  TrainingCheckpoint* checkpoint = nullptr;  // optional: resume from it, save when due, at epoch ends and at a stop
};

struct EpochsDone {
  int epochs_done = 0;            // epochs begun (the last may be cut short by a stop)
  double final_loss = 0.0;        // mean total step loss of the last epoch
  std::vector<double> final_terms;  // means of the named terms over the last epoch
  int64_t steps = 0;              // steps run by this invocation
  bool stopped_early = false;     // by max_minutes or max_steps
};

// The last epoch's mean of the loss term `name` of `loop` (0 when the run
// had no such term).
inline double FinalTerm(const EpochLoop& loop, const EpochsDone& done, const std::string& name) {
  const auto it = std::find(loop.term_names.begin(), loop.term_names.end(), name);
  return it == loop.term_names.end() ? 0.0 : done.final_terms.at(static_cast<size_t>(it - loop.term_names.begin()));
}

// The loop of a checkpointed training command from its options (epochs,
// max_minutes, max_steps), with its checkpoint and loss-term names.
template <class Options>
EpochLoop CheckpointedEpochLoop(const Options& o, int64_t steps_per_epoch, TrainingCheckpoint& checkpoint,
                                std::vector<std::string> term_names) {
  EpochLoop loop;
  loop.epochs = o.epochs;
  loop.steps_per_epoch = steps_per_epoch;
  loop.max_minutes = o.max_minutes;
  loop.max_steps = o.max_steps;
  loop.checkpoint = &checkpoint;
  loop.term_names = std::move(term_names);
  return loop;
}

// The epochs of a training command: before each epoch begin_epoch() (train
// mode, shuffle with run.rng, build the epoch's batches), then step(s) for s
// in [0, steps_per_epoch), each returning its losses; a progress line every
// 20 steps and one per epoch. With a checkpoint, a resumed run continues at
// the saved step with the saved generator states (see TrainingCheckpoint
// for what makes that exact).
EpochsDone RunEpochs(TrainingRun& run, const EpochLoop& loop, const std::function<void()>& begin_epoch,
                     const std::function<StepLosses(int64_t)>& step);
// The same with one loss per step, no named terms and no checkpoint.
EpochsDone RunEpochs(TrainingRun& run, int epochs, int64_t steps_per_epoch, double max_minutes,
                     const std::function<void()>& begin_epoch, const std::function<double(int64_t)>& step);

// The data folder ("" = the default root) or the training-data file
// (motion/training_data.h, `ainb train --export-windows`) data_dir names.
motion::Dataset LoadTrainingData(const std::string& data_dir);

// BeginTraining, then LoadTrainingData(data_dir); with
// mirror_train, mirrored copies of the train split's clips are appended
// (motion::AppendMirroredClips; validation and test stay as recorded).
TrainingRun StartTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                          const std::string& data_dir, std::function<void(const std::string&)> progress,
                          bool mirror_train, const std::string& device = kDefaultDevice);

// The model cards' words for the mirroring (" with left-right mirrored
// copies of every train clip" or ""), after "train split".
const char* MirrorNote(bool mirror);

// Appends mirrored copies of the train clips when `mirror` (logging how many).
void MirrorTrainClips(TrainingRun& run, motion::Dataset& data, bool mirror);

}  // namespace ainb::ml
