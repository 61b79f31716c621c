// The studio's worker job, state by state, with fake jobs.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "app/studio/worker.h"
#include "motion/error.h"

using namespace ainb::studio;
using namespace std::chrono_literals;

namespace {
// Polls until pred holds or 5 s pass.
template <typename Pred>
bool WaitFor(Pred pred) {
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return false;
}

// A job of `steps` steps of 5 ms that reports each step and stops when told.
JobWorker<int>::Job Counting(int value, int steps) {
  return [value, steps](const JobContext& ctx) {
    for (int k = 0; k < steps; ++k) {
      if (!ctx.Report("target", k, steps)) throw ainb::motion::Cancelled();
      std::this_thread::sleep_for(5ms);
    }
    return value;
  };
}
}  // namespace

TEST(Worker, IdleRunningDone) {
  JobWorker<int> w;
  EXPECT_EQ(w.State(), JobState::kIdle);
  EXPECT_FALSE(w.TakeResult());
  w.Start(Counting(7, 4));
  EXPECT_TRUE(w.Busy());
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  EXPECT_EQ(w.Progress().stage, "target");
  EXPECT_EQ(w.Progress().steps, 4);
  const auto r = w.TakeResult();
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, 7);
  EXPECT_EQ(w.State(), JobState::kIdle);  // taken once
  EXPECT_FALSE(w.TakeResult());
}

TEST(Worker, CancelStopsWithin100msAndYieldsNoResult) {
  JobWorker<int> w;
  w.Start(Counting(1, 100000));
  ASSERT_TRUE(WaitFor([&] { return w.Progress().step > 2; }));
  const auto t0 = std::chrono::steady_clock::now();
  w.Cancel();
  EXPECT_EQ(w.State(), JobState::kCancelling);
  ASSERT_TRUE(WaitFor([&] { return !w.Busy(); }));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(ms, 100.0);
  EXPECT_EQ(w.State(), JobState::kIdle);
  EXPECT_FALSE(w.TakeResult());
}

// Start then Cancel before the thread has picked the job up (Esc right
// after P): the job never runs and the worker is idle, not stuck
// "cancelling" (it was, until the document tests found it).
TEST(Worker, CancelBeforeTheJobStartsLeavesItIdle) {
  JobWorker<int> w;
  for (int k = 0; k < 200; ++k) {
    w.Start(Counting(k, 1));
    w.Cancel();
    ASSERT_TRUE(WaitFor([&] { return !w.Busy(); })) << "round " << k << ": " << JobStateName(w.State());
    EXPECT_FALSE(w.TakeResult());
  }
  w.Start(Counting(9, 2));  // and it still runs the next one
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  EXPECT_EQ(*w.TakeResult(), 9);
}

TEST(Worker, RestartDropsTheSupersededResult) {
  JobWorker<int> w;
  const uint64_t a = w.Start(Counting(1, 100000));
  ASSERT_TRUE(WaitFor([&] { return w.Progress().step > 1; }));
  const uint64_t b = w.Start(Counting(2, 3));  // restarts: the first is cancelled
  EXPECT_GT(b, a);
  EXPECT_EQ(w.State(), JobState::kCancelling);
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  uint64_t id = 0;
  const auto r = w.TakeResult(&id);
  ASSERT_TRUE(r);
  EXPECT_EQ(*r, 2);
  EXPECT_EQ(id, b);
}

TEST(Worker, OnlyTheLatestQueuedJobRuns) {
  JobWorker<int> w;
  w.Start(Counting(1, 100000));
  ASSERT_TRUE(WaitFor([&] { return w.Progress().step > 1; }));
  w.Start(Counting(2, 3));
  w.Start(Counting(3, 3));  // replaces 2 before it started
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  EXPECT_EQ(*w.TakeResult(), 3);
}

TEST(Worker, FailureKeepsTheMessageUntilDismissed) {
  JobWorker<int> w;
  w.Start([](const JobContext&) -> int { throw std::runtime_error("model file missing: x.safetensors"); });
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kFailed; }));
  EXPECT_EQ(w.Error(), "model file missing: x.safetensors");
  EXPECT_FALSE(w.TakeResult());
  w.DismissError();
  EXPECT_EQ(w.State(), JobState::kIdle);
  EXPECT_EQ(w.Error(), "");
  // And it works again afterwards.
  w.Start(Counting(5, 1));
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  EXPECT_EQ(*w.TakeResult(), 5);
}

TEST(Worker, DestroyingABusyWorkerCancelsAndJoins) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    JobWorker<int> w;
    w.Start(Counting(1, 100000));
    ASSERT_TRUE(WaitFor([&] { return w.Progress().step > 0; }));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST(Worker, StateNames) {
  EXPECT_STREQ(JobStateName(JobState::kCancelling), "cancelling");
  EXPECT_STREQ(JobStateName(JobState::kFailed), "failed");
}

#ifdef __linux__
TEST(Worker, RunsJobsBelowTheUiThreadsPriority) {
  // The UI frame rate wins on few cores: jobs run under SCHED_IDLE (or at
  // least nice 19), while the calling thread keeps its own policy.
  int caller_policy = -1;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &caller_policy, &p);
  JobWorker<int> w;
  w.Start([](const JobContext&) {
    int policy = -1;
    sched_param q{};
    pthread_getschedparam(pthread_self(), &policy, &q);
    const int nice_value = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
    return policy == SCHED_IDLE ? 1000 : nice_value;
  });
  ASSERT_TRUE(WaitFor([&] { return w.State() == JobState::kDone; }));
  const auto r = w.TakeResult();
  ASSERT_TRUE(r);
  EXPECT_TRUE(*r == 1000 || *r == 19) << "job thread: policy/nice " << *r;
  int after = -1;
  pthread_getschedparam(pthread_self(), &after, &p);
  EXPECT_EQ(after, caller_policy);
}
#endif

// Cancellation is typed: a job that throws motion::Cancelled ends idle (not
// failed), whatever its message; any other exception is a failure, even one
// whose text reads "cancelled".
TEST(Worker, CancelledIsATypeNotAText) {
  JobWorker<int> w;
  w.Start([](const JobContext&) -> int { throw ainb::motion::Cancelled(); });
  ASSERT_TRUE(WaitFor([&] { return !w.Busy(); }));
  EXPECT_EQ(w.State(), JobState::kIdle);
  EXPECT_EQ(w.Error(), "");
  w.Start([](const JobContext&) -> int { throw std::runtime_error("cancelled"); });
  ASSERT_TRUE(WaitFor([&] { return !w.Busy(); }));
  EXPECT_EQ(w.State(), JobState::kFailed);
  EXPECT_EQ(w.Error(), "cancelled");
}
