// BackgroundWorker: each started job runs exactly once, on the worker thread, unless it is
// withdrawn before the worker takes it, and then never.
#include "controller/mujoco/background_worker.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace biomorph {
namespace {

TEST(BackgroundWorker, EveryStartedJobRunsOnceOnTheWorkerThread) {
  std::atomic<int> runs{0};
  std::atomic<bool> on_caller{false};
  const std::thread::id caller = std::this_thread::get_id();
  BackgroundWorker worker([&] {
    if (std::this_thread::get_id() == caller) on_caller = true;
    ++runs;
  });
  for (int i = 0; i < 200; ++i) {
    worker.Start();
    worker.Wait();
    ASSERT_EQ(runs.load(), i + 1);
  }
  EXPECT_FALSE(on_caller.load());
  EXPECT_FALSE(worker.Withdraw()) << "nothing is in flight";
}

TEST(BackgroundWorker, AWithdrawnJobNeverRunsAndAnyOtherRunsOnce) {
  std::atomic<int> runs{0};
  BackgroundWorker worker([&] { ++runs; });
  int withdrawn = 0;
  const int starts = 2000;
  for (int i = 0; i < starts; ++i) {
    // Every 100th start after a pause longer than the worker's spin, so that it is asleep and a
    // withdrawal right after the start usually wins; the others race a spinning worker.
    if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    worker.Start();
    if (worker.Withdraw()) {
      ++withdrawn;
    } else {
      worker.Wait();
    }
    ASSERT_EQ(runs.load() + withdrawn, i + 1) << "start " << i;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a withdrawn job left running would show now
  EXPECT_EQ(runs.load() + withdrawn, starts);
  RecordProperty("withdrawn", withdrawn);
  EXPECT_FALSE(worker.Withdraw());
  // The worker still takes jobs after withdrawals.
  worker.Start();
  worker.Wait();
  EXPECT_EQ(runs.load() + withdrawn, starts + 1);
}

// The hand-overs spin while the process has fewer workers than cores, and block at once with as
// many (they then run every job all the same).
TEST(BackgroundWorker, SpinsOnlyWhileTheWorkersAreFewerThanTheCores) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ASSERT_TRUE(internal::SpinningAllowed()) << "no worker alive yet";
  std::atomic<int> runs{0};
  std::vector<std::unique_ptr<BackgroundWorker>> workers;
  for (int k = 0; k < cores; ++k) {
    EXPECT_TRUE(internal::SpinningAllowed()) << k << " workers";
    workers.push_back(std::make_unique<BackgroundWorker>([&] { ++runs; }));
  }
  EXPECT_FALSE(internal::SpinningAllowed()) << cores << " workers on " << cores << " cores";
  for (int i = 0; i < 50; ++i) {
    for (auto& w : workers) w->Start();
    for (auto& w : workers) w->Wait();
  }
  EXPECT_EQ(runs.load(), 50 * cores);
  workers.pop_back();
  EXPECT_TRUE(internal::SpinningAllowed()) << "one worker fewer";
}

}  // namespace
}  // namespace biomorph
