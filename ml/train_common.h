// Set-up shared by the training commands. ml-internal.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>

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
  // max_minutes <= 0: never.
  bool OutOfTime(double max_minutes) const { return max_minutes > 0 && Seconds() > max_minutes * 60.0; }
};

// BeginTraining, then loads the data folder ("" = the default root).
TrainingRun StartTraining(const std::string& command, const std::string& out, int threads, uint64_t seed,
                          const std::string& data_dir, std::function<void(const std::string&)> progress);

}  // namespace ainb::ml
