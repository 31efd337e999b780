// SIGINT, SIGTERM and SIGHUP during a run: the handler only records the signal; the simulation
// loop polls InterruptSignal() and stops by throwing CliError(kExitInterrupted), so that every
// output's destructor removes its temporary files (nothing is left behind) and ffmpeg is stopped.
#pragma once

namespace biomorph {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers
  ~InterruptGuard();  // restores the previous ones
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// The signal received since the guard was installed, or 0.
int InterruptSignal();

}  // namespace biomorph
