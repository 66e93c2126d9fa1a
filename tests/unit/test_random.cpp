// The portable generator of the SDK (sdk/random.hpp): its uniforms lie in the open interval (0, 1)
// for every bit pattern, including the extremes where rounding could give 0 or 1; the same seed,
// stream and index give the same sequence; the sample mean and variance are those of U(0, 1).
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "hsdpm/sdk/random.hpp"

using hsdpm::sdk::CounterRng;

TEST(CounterRng, UniformIsInsideTheOpenUnitIntervalForEveryBitPattern) {
  EXPECT_EQ(CounterRng::open_unit(0), 0x1.0p-53);
  EXPECT_EQ(CounterRng::open_unit(~uint64_t{0}), 1.0 - 0x1.0p-53);
  EXPECT_LT(CounterRng::open_unit(~uint64_t{0}), 1.0);
  for (uint64_t k = 0; k < 4096; ++k) {
    const double lo = CounterRng::open_unit(k), hi = CounterRng::open_unit(~k);
    ASSERT_GT(lo, 0.0);
    ASSERT_LT(hi, 1.0);
  }
}

TEST(CounterRng, SameKeyGivesTheSameSequence) {
  CounterRng a(42, 3, 7), b(42, 3, 7), c(42, 3, 8);
  int differ = 0;
  for (int k = 0; k < 1000; ++k) {
    const double x = a.uniform();
    ASSERT_EQ(x, b.uniform());
    differ += x != c.uniform();
  }
  EXPECT_EQ(differ, 1000);
}

// n = 1e6 draws: the mean's standard error is sqrt(1/12 / n) = 2.9e-4, the variance's
// sqrt(1/180 / n) = 7.5e-5; 5 standard errors each.
TEST(CounterRng, MomentsAreThoseOfTheUnitUniform) {
  CounterRng rng(1, 0, 0);
  const int n = 1000000;
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const double x = rng.uniform();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(var, 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
}
