#pragma once
// When a video frame is due: frames are taken at the simulated times t_k = start + k / fps,
// k = 0, 1, 2, ...; frame k is taken at the first simulation time t >= t_k (within a relative
// tolerance of 1e-9 so that accumulated time steps such as 0.1 = 50 x 0.002 hit the instant).

#include <cstdint>

namespace biomorph {

class FrameClock {
 public:
  // Throws std::invalid_argument unless fps > 0 and start_time are finite.
  explicit FrameClock(double fps, double start_time = 0.0);

  // Number of frame instants reached by time t and not yet taken; marks them taken. When a time
  // step spans several instants the caller writes the current image that many times, so the video
  // keeps the simulated time scale.
  int Take(double t);
  // Whether Take(t) would return > 0 (does not mark anything).
  bool Due(double t) const;

  double NextFrameTime() const { return FrameTime(next_); }
  double FrameTime(int64_t k) const { return start_ + static_cast<double>(k) / fps_; }
  int64_t frames_taken() const { return next_; }
  double fps() const { return fps_; }
  void Reset(double start_time);

 private:
  int64_t LastReached(double t) const;  // largest k with t_k <= t (+ tolerance), or -1

  double fps_;
  double start_;
  int64_t next_ = 0;  // index of the next frame instant
};

}  // namespace biomorph
