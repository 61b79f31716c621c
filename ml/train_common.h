// Set-up shared by the training commands. ml-internal.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "motion/dataset.h"

namespace ainb::ml {

// Checks that `out`'s folder exists (motion::Error naming `out` otherwise),
// sets the thread count and seeds torch, so a run fails before any work.
void BeginTraining(const std::string& command, const std::string& out, int threads, uint64_t seed);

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
  void LogStep(int epoch, int epochs, int64_t step, int64_t steps_per_epoch, double mean_loss, double epoch_seconds) const;
  // max_minutes <= 0: never.
  bool OutOfTime(double max_minutes) const { return max_minutes > 0 && Seconds() > max_minutes * 60.0; }
};

// 0, 1, ..., n - 1 in a random order drawn from rng.
std::vector<int64_t> ShuffledIndices(int64_t n, std::mt19937_64& rng);

// The epochs of a training command: before each epoch begin_epoch() (shuffle,
// build the epoch's batches), then step(s) for s in [0, steps_per_epoch),
// each returning its loss; a progress line every 20
// steps (TrainingRun::LogStep) and one per epoch (LogEpoch). Stops early,
// at a step boundary, once max_minutes (> 0) have passed since the run began.
struct EpochsDone {
  int epochs_done = 0;      // epochs begun (the last may be cut short by max_minutes)
  double final_loss = 0.0;  // mean step loss of the last epoch
  bool out_of_time = false;
};
EpochsDone RunEpochs(const TrainingRun& run, int epochs, int64_t steps_per_epoch, double max_minutes,
                     const std::function<void()>& begin_epoch, const std::function<double(int64_t)>& step);

// BeginTraining, then loads the data folder ("" = the default root).
TrainingRun StartTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                          const std::string& data_dir, std::function<void(const std::string&)> progress);

}  // namespace ainb::ml
