#include "controller/mujoco/background_worker.h"

#include <algorithm>
#include <chrono>

namespace biomorph {
namespace {

// How long either side polls before it sleeps on the condition variable.
constexpr std::chrono::microseconds kSpin{200};

// The workers alive in this process (internal::SpinningAllowed).
std::atomic<int> g_live_workers{0};
const int kCores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

using internal::Pause;

template <typename Done>
bool SpinUntil(Done done) {
  if (!internal::SpinningAllowed()) return done();
  const auto until = std::chrono::steady_clock::now() + kSpin;
  do {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
      Pause();
    }
  } while (std::chrono::steady_clock::now() < until);
  return done();
}

}  // namespace

namespace internal {
bool SpinningAllowed() { return g_live_workers.load(std::memory_order_relaxed) < kCores; }
}  // namespace internal

BackgroundWorker::BackgroundWorker(std::function<void()> job) : job_(std::move(job)), thread_([this] { Loop(); }) {
  g_live_workers.fetch_add(1, std::memory_order_relaxed);
}

BackgroundWorker::~BackgroundWorker() {
  Wait();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.store(kStop, std::memory_order_release);
  }
  cv_.notify_all();
  thread_.join();
  g_live_workers.fetch_sub(1, std::memory_order_relaxed);
}

void BackgroundWorker::Start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_.store(kQueued, std::memory_order_release);
  }
  cv_.notify_all();
}

void BackgroundWorker::Wait() {
  auto idle = [this] { return state_.load(std::memory_order_acquire) == kIdle; };
  if (SpinUntil(idle)) return;
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, idle);
}

bool BackgroundWorker::Withdraw() {
  int queued = kQueued;
  // The worker takes a job by the same exchange (kQueued to kRunning), so exactly one side wins it.
  return state_.compare_exchange_strong(queued, kIdle, std::memory_order_acq_rel);
}

void BackgroundWorker::Loop() {
  auto has_work = [this] {
    const int s = state_.load(std::memory_order_acquire);
    return s == kQueued || s == kStop;
  };
  for (;;) {
    if (!SpinUntil(has_work)) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, has_work);
    }
    int queued = kQueued;
    if (!state_.compare_exchange_strong(queued, kRunning, std::memory_order_acq_rel)) {
      if (queued == kStop) return;
      continue;  // withdrawn before it began
    }
    job_();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      state_.store(kIdle, std::memory_order_release);
    }
    cv_.notify_all();
  }
}

}  // namespace biomorph
