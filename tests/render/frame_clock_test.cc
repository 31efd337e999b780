#include "render/frame_clock.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace biomorph {
namespace {

// Simulates with step dt for duration T; each frame k must be taken at the first step time
// t >= k / fps, i.e. 0 <= t - k / fps < dt, and every k with k / fps <= T taken exactly once.
void CheckSchedule(double fps, double dt, double T) {
  FrameClock clock(fps);
  int64_t expected_next = 0;
  double t = 0, t_prev = -1;
  const int steps = static_cast<int>(std::llround(T / dt));
  for (int s = 0; s <= steps; ++s) {
    const int n = clock.Take(t);
    for (int i = 0; i < n; ++i) {
      // instant k is reached at this step and was not at the previous one: t_prev < t_k <= t
      const double tk = static_cast<double>(expected_next) / fps;
      EXPECT_LE(tk, t + 1e-9) << "frame " << expected_next << " taken early at t=" << t;
      EXPECT_GT(tk, t_prev + 1e-9) << "frame " << expected_next << " taken late at t=" << t;
      ++expected_next;
    }
    // and no reached instant is left over
    EXPECT_GT(static_cast<double>(expected_next) / fps, t + 1e-9) << "frame " << expected_next << " missed";
    t_prev = t;
    t += dt;  // accumulate like mjData::time does
  }
  const double t_end = t_prev;
  EXPECT_EQ(clock.frames_taken(), static_cast<int64_t>(std::floor(t_end * fps + 1e-6)) + 1);
  EXPECT_EQ(clock.frames_taken(), expected_next);
}

TEST(FrameClock, FramesAtMultiplesOfThePeriodSmallSteps) { CheckSchedule(30, 0.002, 2.0); }
TEST(FrameClock, FramesWhenPeriodIsAMultipleOfTheStep) { CheckSchedule(50, 0.002, 1.0); }  // 0.02 = 10 dt
TEST(FrameClock, StepsLongerThanThePeriodRepeatFrames) { CheckSchedule(30, 0.1, 1.0); }

TEST(FrameClock, AccumulatedTimeHitsTheInstantExactly) {
  // 0.1 s = 50 steps of 0.002 accumulated in floating point lands just below 0.1; the frame at
  // t = 0.1 (fps 10, k = 1) must be taken at that step, not one step later.
  FrameClock clock(10);
  double t = 0;
  EXPECT_EQ(clock.Take(t), 1);
  for (int i = 0; i < 49; ++i) {
    t += 0.002;
    EXPECT_EQ(clock.Take(t), 0) << i;
  }
  t += 0.002;
  EXPECT_EQ(clock.Take(t), 1);
  EXPECT_NEAR(clock.NextFrameTime(), 0.2, 1e-15);
}

TEST(FrameClock, DueDoesNotConsume) {
  FrameClock clock(25, 1.0);
  EXPECT_FALSE(clock.Due(0.5));
  EXPECT_EQ(clock.Take(0.5), 0);
  EXPECT_TRUE(clock.Due(1.0));
  EXPECT_TRUE(clock.Due(1.0));
  EXPECT_EQ(clock.Take(1.0), 1);
  EXPECT_FALSE(clock.Due(1.0));
  EXPECT_EQ(clock.Take(1.0 + 3.0 / 25), 3);
  EXPECT_DOUBLE_EQ(clock.NextFrameTime(), 1.0 + 4.0 / 25);
  clock.Reset(0);
  EXPECT_EQ(clock.frames_taken(), 0);
}

TEST(FrameClock, RejectsBadInput) {
  EXPECT_THROW(FrameClock(0), std::invalid_argument);
  EXPECT_THROW(FrameClock(-30), std::invalid_argument);
  EXPECT_THROW(FrameClock(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(FrameClock(30, std::nan("")), std::invalid_argument);
  FrameClock clock(30);
  EXPECT_EQ(clock.Take(std::nan("")), 0);
  EXPECT_THROW(clock.Take(std::numeric_limits<double>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
