// One background thread that runs a fixed job on request: Start() hands the job over, Wait()
// returns when it has finished. The job is given once, at construction (nothing is allocated per
// request). Both sides spin briefly before blocking on a condition variable, so a hand-over costs
// microseconds when the job is short and no core is burnt while the other side is busy for long;
// they block at once while the process has as many workers as cores (internal::SpinningAllowed).
//
// The pipelined controller (HandController with delay=period) runs its control update here while
// the calling thread steps the physics.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace biomorph {
namespace internal {

// A polling pause: tells the core (or its hyper-thread sibling, which may be the other side) that
// this is a spin loop.
inline void Pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Whether the workers' hand-overs spin before they block: while fewer workers are alive in the
// process than it has cores. With as many (several controllers, each with its worker: a model of
// several hands, or controllers in threads), a spinning side would take the core that the side it
// waits for needs: on 2 cores two hands' pipelined loop then ran at 6.7x real time, against 13.6x
// on the calling thread alone (BM_EveryHandClosedLoop).
bool SpinningAllowed();

}  // namespace internal

class BackgroundWorker {
 public:
  explicit BackgroundWorker(std::function<void()> job);
  ~BackgroundWorker();  // waits for a running job, then joins the thread
  BackgroundWorker(const BackgroundWorker&) = delete;
  BackgroundWorker& operator=(const BackgroundWorker&) = delete;

  // Runs the job once on the worker thread. Precondition: no job in flight (call Wait first).
  void Start();
  // Blocks until the job started last has finished (returns at once when none is in flight).
  void Wait();
  // Withdraws the job started last if the worker has not begun it yet: true when withdrawn (it
  // will not run; the caller may run it itself), false when it is running or done (then Wait).
  bool Withdraw();

 private:
  enum State : int { kIdle = 0, kQueued = 1, kRunning = 2, kStop = 3 };
  void Loop();

  std::function<void()> job_;
  std::atomic<int> state_{kIdle};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread thread_;
};

}  // namespace biomorph
