// A background job runner for the studio (the prediction runs here so the UI
// keeps its frame rate). Plain class, no UI, no torch: unit-tested with fake
// jobs.
//
// States: idle -> running -> done | failed | idle (cancelled);
// running -> cancelling (Cancel, or Start while running) -> idle, or running
// the queued job. Only the latest Start's job may produce a result: a result
// of a superseded job is discarded, so results never mix.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "motion/error.h"
#endif

namespace ainb::studio {

enum class JobState { kIdle, kRunning, kCancelling, kDone, kFailed };
inline const char* JobStateName(JobState state) {
  switch (state) {
    case JobState::kIdle: return "idle";
    case JobState::kRunning: return "running";
    case JobState::kCancelling: return "cancelling";
    case JobState::kDone: return "done";
    case JobState::kFailed: return "failed";
  }
  return "?";
}

// What a running job last reported.
struct JobProgress {
  std::string stage;  // job-defined, e.g. "target", "transition"
  int step = 0, steps = 0;
};

// Handed to the job. Report() returns false once the job should stop (it
// then returns or throws anything, best motion::Cancelled; the worker treats
// it as cancelled). A job that throws motion::Cancelled is cancelled, not
// failed, whoever asked it to stop.
class JobContext {
 public:
  virtual ~JobContext() = default;
  virtual bool Report(const std::string& stage, int step, int steps) const = 0;
  virtual bool Cancelled() const = 0;
};

template <typename Result>
class JobWorker {
 public:
  using Job = std::function<Result(const JobContext&)>;

  // low_priority: the thread runs below the UI (SCHED_IDLE, else nice 19);
  // tests that must finish on a loaded machine pass false.
  explicit JobWorker(bool low_priority = true) : low_priority_(low_priority), thread_([this] { Loop(); }) {}
  ~JobWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
      pending_ = nullptr;
      cancel_.store(true);
    }
    wake_.notify_all();
    thread_.join();
  }
  JobWorker(const JobWorker&) = delete;
  JobWorker& operator=(const JobWorker&) = delete;

  // Queues job and returns its id (increasing). A running job is cancelled
  // first; a job queued before and not started yet is dropped. A result or
  // error not taken yet is discarded.
  uint64_t Start(Job job) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = std::move(job);
    const uint64_t id = ++last_id_;
    result_.reset();
    error_.clear();
    if (executing_) {
      cancel_.store(true);
      state_ = JobState::kCancelling;
    } else {
      state_ = JobState::kRunning;
    }
    wake_.notify_all();
    return id;
  }
  // Asks the running job to stop and drops a queued one. A job the thread
  // has not picked up yet never runs: the state is idle at once.
  void Cancel() {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = nullptr;
    if (executing_) {
      cancel_.store(true);
      state_ = JobState::kCancelling;
    } else if (state_ == JobState::kRunning || state_ == JobState::kCancelling) {
      state_ = JobState::kIdle;
    }
  }
  JobState State() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }
  JobProgress Progress() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return progress_;
  }
  // Busy: running or cancelling (a job still holds the thread).
  bool Busy() const {
    const JobState s = State();
    return s == JobState::kRunning || s == JobState::kCancelling;
  }
  // When done: the result (once; the state becomes idle) and its job id.
  std::optional<Result> TakeResult(uint64_t* id = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ != JobState::kDone || !result_) return std::nullopt;
    std::optional<Result> r = std::move(result_);
    result_.reset();
    state_ = JobState::kIdle;
    if (id) *id = result_id_;
    return r;
  }
  // When failed: the job's message; the state stays failed until dismissed.
  std::string Error() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }
  void DismissError() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ == JobState::kFailed) state_ = JobState::kIdle;
    error_.clear();
  }
  // Wall time of the last finished job (ms), and of the cancellation
  // (Cancel to stop), for the UI and tests.
  double LastJobMs() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_job_ms_;
  }

 private:
  class Context final : public JobContext {
   public:
    Context(JobWorker* w) : w_(w) {}
    bool Report(const std::string& stage, int step, int steps) const override {
      {
        std::lock_guard<std::mutex> lock(w_->mutex_);
        w_->progress_ = {stage, step, steps};
      }
      return !w_->cancel_.load();
    }
    bool Cancelled() const override { return w_->cancel_.load(); }

   private:
    JobWorker* w_;
  };

  void Loop() {
#ifdef __linux__
    // Below the UI thread and the rasteriser: on few cores the frame rate
    // matters more than the prediction's latency. SCHED_IDLE runs the thread
    // only on otherwise idle CPU time (allowed unprivileged, per thread);
    // nice 19 is the fallback where that is refused. Failure of both just
    // leaves the default priority. See scripts/bench_studio.sh.
    if (low_priority_) {
      setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 19);
      sched_param idle_param{};
      pthread_setschedparam(pthread_self(), SCHED_IDLE, &idle_param);
    }
#endif
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return quit_ || pending_ != nullptr; });
      if (quit_) return;
      Job job = std::move(pending_);
      pending_ = nullptr;
      const uint64_t id = last_id_;
      cancel_.store(false);
      state_ = JobState::kRunning;
      executing_ = true;
      progress_ = {};
      lock.unlock();
      const auto t0 = std::chrono::steady_clock::now();
      Context ctx(this);
      std::optional<Result> result;
      std::string error;
      bool cancelled = false;
      try {
        result.emplace(job(ctx));
      } catch (const motion::Cancelled&) {
        cancelled = true;  // typed: a stop asked for, not a failure
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "unknown error";
      }
      lock.lock();
      executing_ = false;
      last_job_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (pending_ != nullptr) continue;  // superseded: the queued job runs next, this outcome is dropped
      if (cancelled || cancel_.load() || id != last_id_) {
        state_ = JobState::kIdle;
      } else if (result) {
        result_ = std::move(result);
        result_id_ = id;
        state_ = JobState::kDone;
      } else {
        error_ = error;
        state_ = JobState::kFailed;
      }
    }
  }

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Job pending_;
  bool quit_ = false;
  bool executing_ = false;  // the thread is inside a job
  std::atomic<bool> cancel_{false};
  JobState state_ = JobState::kIdle;
  JobProgress progress_;
  std::optional<Result> result_;
  uint64_t last_id_ = 0, result_id_ = 0;
  std::string error_;
  double last_job_ms_ = 0.0;
  const bool low_priority_;
  std::thread thread_;  // last: starts after every member is ready
};

}  // namespace ainb::studio
