#include "render/frame_clock.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace biomorph {

namespace {
constexpr double kRelTol = 1e-9;
}

FrameClock::FrameClock(double fps, double start_time) : fps_(fps), start_(start_time) {
  if (!std::isfinite(fps) || !(fps > 0) || !std::isfinite(start_time)) {
    std::ostringstream os;
    os << "FrameClock: fps = " << fps << " must be finite and > 0, start_time = " << start_time
       << " must be finite";
    throw std::invalid_argument(os.str());
  }
}

void FrameClock::Reset(double start_time) {
  if (!std::isfinite(start_time)) throw std::invalid_argument("FrameClock::Reset: start_time is not finite");
  start_ = start_time;
  next_ = 0;
}

int64_t FrameClock::LastReached(double t) const {
  if (std::isnan(t) || !(t >= start_ - kRelTol * std::max(1.0, std::fabs(start_)))) return -1;
  if (!std::isfinite(t) || (t - start_) * fps_ > 1e15) {
    std::ostringstream os;
    os << "FrameClock: time " << t << " is out of range";
    throw std::invalid_argument(os.str());
  }
  // Tolerance in units of frames: a relative 1e-9 of the time, at least 1e-9 s.
  const double tol = kRelTol * std::max(1.0, std::fabs(t)) * fps_;
  int64_t k = static_cast<int64_t>(std::floor((t - start_) * fps_ + tol));
  // Guard against the division's rounding: make t_k <= t + tol hold exactly for the returned k.
  while (k >= 0 && FrameTime(k) > t + tol / fps_) --k;
  while (FrameTime(k + 1) <= t + tol / fps_) ++k;
  return k;
}

int FrameClock::Take(double t) {
  const int64_t last = LastReached(t);
  if (last < next_) return 0;
  const int64_t n = last - next_ + 1;
  next_ = last + 1;
  return static_cast<int>(std::min<int64_t>(n, 1 << 30));
}

bool FrameClock::Due(double t) const { return LastReached(t) >= next_; }

}  // namespace biomorph
