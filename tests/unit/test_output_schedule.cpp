// io::OutputSchedule, the rule every output at an interval follows (docs/running.md): t = 0, the
// first step end at or past each multiple (within 1e-6 dt, since step ends are k dt), and the time
// the run stopped unless an output already has it.
#include <gtest/gtest.h>

#include <vector>

#include "hsdpm/io/output_schedule.hpp"

TEST(OutputSchedule, AtZeroAtEachMultipleAndAtTheEnd) {
  const double dt = 0.003, interval = 0.01;
  hsdpm::io::OutputSchedule schedule(interval, dt);
  std::vector<double> times;
  const auto step_end = [&](double t) {
    if (schedule.due(t)) {
      times.push_back(t);
      schedule.wrote(t);
    }
  };
  step_end(0.0);
  for (int k = 1; k <= 8; ++k) step_end(k * dt);  // 0.003 .. 0.024
  // The first step ends at or past 0.01 and 0.02: 0.012 and 0.021.
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times[0], 0.0);
  EXPECT_DOUBLE_EQ(times[1], 4 * dt);
  EXPECT_DOUBLE_EQ(times[2], 7 * dt);
  EXPECT_TRUE(schedule.final_due(8 * dt)) << "the run stopped between two multiples";
  EXPECT_FALSE(schedule.final_due(7 * dt)) << "the last output has this time already";
  EXPECT_DOUBLE_EQ(schedule.last_time(), 7 * dt);
}

TEST(OutputSchedule, AStepEndARoundingBelowAMultipleCountsAsOnIt) {
  const double dt = 1e-4;
  hsdpm::io::OutputSchedule schedule(0.001, dt);
  schedule.wrote(0.0);
  EXPECT_FALSE(schedule.due(0.0009));
  EXPECT_TRUE(schedule.due(0.001 - 1e-12)) << "10 x 1e-4 summed or multiplied can land an ulp below 0.001";
  EXPECT_TRUE(hsdpm::io::OutputSchedule(0.001, dt).final_due(0.0)) << "nothing written yet";
}
