#include "common/control/governor/inter_sample.h"

#include <gtest/gtest.h>

#include <random>

namespace fg::control {
namespace {

// For a cubic path the Hermite interpolant is the path itself: its range is the path's range,
// here against 20,001 samples of random cubics on [0, h].
TEST(InterSample, RangeOfACubicIsExact) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coefficient(-50.0, 50.0);
  const double h = 0.05;
  int with_interior_extremum = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const double c0 = coefficient(rng), c1 = coefficient(rng), c2 = 20 * coefficient(rng), c3 = 400 * coefficient(rng);
    auto p = [&](double t) { return c0 + t * (c1 + t * (c2 + t * c3)); };
    auto dp = [&](double t) { return c1 + t * (2 * c2 + t * 3 * c3); };
    const InterSampleRange range = hermite_range(p(0), dp(0), p(h), dp(h), h);
    double lower = p(0), upper = p(0);
    for (int i = 1; i <= 20000; ++i) {
      lower = std::min(lower, p(h * i / 20000));
      upper = std::max(upper, p(h * i / 20000));
    }
    const double tolerance = 1e-9 * (1.0 + upper - lower);
    EXPECT_LE(range.lower, lower + tolerance) << "trial " << trial;
    EXPECT_GE(range.upper, upper - tolerance) << "trial " << trial;
    EXPECT_NEAR(range.lower, lower, 1e-6 * (1.0 + upper - lower)) << "trial " << trial;
    EXPECT_NEAR(range.upper, upper, 1e-6 * (1.0 + upper - lower)) << "trial " << trial;
    with_interior_extremum += upper > std::max(p(0), p(h)) + 1e-6 || lower < std::min(p(0), p(h)) - 1e-6;
  }
  EXPECT_GT(with_interior_extremum, 50);
}

TEST(InterSample, LinearAndConstantPathsHaveTheirEndsAsRange) {
  const InterSampleRange line = hermite_range(1.0, 20.0, 2.0, 20.0, 0.05);
  EXPECT_DOUBLE_EQ(line.lower, 1.0);
  EXPECT_DOUBLE_EQ(line.upper, 2.0);
  const InterSampleRange constant = hermite_range(3.0, 0.0, 3.0, 0.0, 0.05);
  EXPECT_DOUBLE_EQ(constant.lower, 3.0);
  EXPECT_DOUBLE_EQ(constant.upper, 3.0);
}

// A peak between samples: ẏ = −2.99 at both ends, rising then falling (the fault trial's shape).
TEST(InterSample, FindsThePeakBetweenTwoSamples) {
  const InterSampleRange range = hermite_range(-2.99, -1.2, -2.99, 1.2, 0.05);
  EXPECT_NEAR(range.lower, -2.99 - 1.2 * 0.05 / 4, 1e-12);  // p(h/2) = p0 + h (d0 − d1) / 8
  EXPECT_DOUBLE_EQ(range.upper, -2.99);
}

}  // namespace
}  // namespace fg::control
