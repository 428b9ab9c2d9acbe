#include "services/fgctl/rate_window.h"

#include <gtest/gtest.h>

namespace fg::fgctl {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(RateWindow, TwentyHertzArrivalsReadTwentyHertz) {
  RateWindow rates(100);
  for (int i = 0; i < 50; ++i) rates.add(1000 * kMs + 50 * kMs * i + (i % 2) * kMs, 50 * kMs * i);
  const RateReport r = rates.report();
  EXPECT_EQ(r.intervals, 49);
  EXPECT_NEAR(r.rate_hz, 20.0, 0.05);
  EXPECT_NEAR(r.min_s, 0.049, 1e-9);
  EXPECT_NEAR(r.max_s, 0.051, 1e-9);
}

// What the Fast DDS reader of a Cyclone writer was handed on joining: 20 samples of 1 s written
// at 20 Hz, resent within 3 ms, the next one's arrival stamped before them; then 20 Hz.
TEST(RateWindow, TheBurstOfJoiningIsNotMeasured) {
  RateWindow rates(100);
  const std::int64_t join = 5000 * kMs, clock_offset = 777 * kMs;  // the writer's clock is not ours
  for (int i = 0; i < 20; ++i) {
    rates.add(join + i * kMs / 7, 50 * kMs * i + clock_offset);
    EXPECT_FALSE(rates.caught_up()) << i;
  }
  rates.add(join - 6 * kMs, 50 * kMs * 20 + clock_offset);  // arrived before the resends were handed over
  for (int i = 21; i < 100; ++i) rates.add(join - 6 * kMs + 50 * kMs * (i - 20), 50 * kMs * i + clock_offset);
  EXPECT_TRUE(rates.caught_up());
  const RateReport r = rates.report();
  EXPECT_EQ(r.intervals, 79);  // from sample 20 on
  EXPECT_NEAR(r.rate_hz, 20.0, 1e-6);
  EXPECT_GT(r.min_s, 0.0);
}

TEST(RateWindow, WithoutSourceTimesEveryIntervalCounts) {
  RateWindow rates(3);
  for (int i = 0; i < 6; ++i) rates.add(100 * kMs * i, 0);
  EXPECT_EQ(rates.report().intervals, 3);  // the window keeps the last 3
  EXPECT_NEAR(rates.report().rate_hz, 10.0, 1e-9);
}

TEST(RateWindow, FewerThanTwoSamplesReportNothing) {
  RateWindow rates(10);
  EXPECT_EQ(rates.report().intervals, 0);
  rates.add(kMs, kMs);
  EXPECT_EQ(rates.report().intervals, 0);
  EXPECT_EQ(rates.report().rate_hz, 0.0);
}

}  // namespace
}  // namespace fg::fgctl
